// The Chipmunk adapter (Chipmunk 7.0.3, cpFloat double): see
// engines/chipmunk/README.md.
#pragma once

#include "engines/engine.h"

namespace modalbench::engines::chipmunk {

/// The Chipmunk engine and its variants: step (cpSpaceStep at Chipmunk's
/// defaults) and corrected (each joint's error corrected in full every step).
const Engine& engine();

}  // namespace modalbench::engines::chipmunk
