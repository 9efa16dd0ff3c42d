// The ODE adapter (ODE 0.16, double precision): see engines/ode/README.md.
#pragma once

#include "engines/engine.h"

namespace modalbench::engines::ode {

/// The ODE engine and its variants: step (dWorldStep), quickstep (dWorldQuickStep).
const Engine& engine();

}  // namespace modalbench::engines::ode
