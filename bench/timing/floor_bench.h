// The floor_check/ benchmarks of modalbench-bench: core's steppers, the cost
// floor, timed side by side with the same schemes written as straight-line
// code, so that the floor cannot regress unseen.
#pragma once

namespace modalbench::timing {

/// Registers floor_check/semi-implicit-euler/paper and floor_check/rk4/paper:
/// alternating blocks of core's step and a hand-written straight-line step
/// of the same scheme, with counters core_ns, straight_ns and
/// core_over_straight (the ratio measured side by side). A run whose two
/// steppers do not compute the same numbers ends with an error.
void register_floor_check_benchmarks();

}  // namespace modalbench::timing
