// The Box2D adapter (Box2D 2.4.1, single precision): see engines/box2d/README.md.
#pragma once

#include "engines/engine.h"

namespace modalbench::engines::box2d {

/// The Box2D engine and its variants: step (b2World::Step at Box2D's
/// recommended 8 velocity and 3 position iterations) and converged (the same
/// step with its solver's iterations far past convergence).
const Engine& engine();

}  // namespace modalbench::engines::box2d
