// The Simbody adapter (Simbody 3.7): see engines/simbody/README.md.
#pragma once

#include "engines/engine.h"

namespace modalbench::engines::simbody {

/// The Simbody engine: its integrators at a fixed step, and Runge-Kutta-
/// Merson under its own accuracy control.
const Engine& engine();

}  // namespace modalbench::engines::simbody
