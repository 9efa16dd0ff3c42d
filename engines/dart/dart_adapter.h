// The DART adapter (DART 6.12): see engines/dart/README.md.
#pragma once

#include "engines/engine.h"

namespace modalbench::engines::dart {

/// The DART engine and its one variant: step (World::step, DART's
/// semi-implicit Euler, in joint coordinates).
const Engine& engine();

}  // namespace modalbench::engines::dart
