// The Bullet adapter (Bullet 3.24, double precision): see
// engines/bullet/README.md.
#pragma once

#include "engines/engine.h"

namespace modalbench::engines::bullet {

/// The Bullet engine and its variants: multibody (btMultiBody, reduced
/// coordinates) and rigidbody (btRigidBody with joint constraints).
const Engine& engine();

}  // namespace modalbench::engines::bullet
