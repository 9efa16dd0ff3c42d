// Counts the C++ heap allocations (operator new) of the engines_test binary,
// which replaces the global operator new for that purpose. An engine
// written in C, or one that allocates nothing while stepping, lets a test
// attribute any allocation during its steps to the adapter.
#pragma once

namespace modalbench::testing {

/// Number of operator new calls in the process so far.
long allocations();

}  // namespace modalbench::testing
