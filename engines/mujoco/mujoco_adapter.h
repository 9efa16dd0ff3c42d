// The MuJoCo adapter (MuJoCo 2.2.2): see engines/mujoco/README.md.
#pragma once

#include "engines/engine.h"

namespace modalbench::engines::mujoco {

/// The MuJoCo engine and its variants: euler, rk4, implicit.
const Engine& engine();

}  // namespace modalbench::engines::mujoco
