// modalbench stability: the largest stable step of engine variants on a
// scenario (bench/stability/ does the work).
#include <algorithm>
#include <iostream>
#include <thread>

#include <fmt/format.h>

#include "bench/cli/commands.h"
#include "bench/stability/command.h"
#include "core/error.h"

namespace modalbench::cli {

int run_stability(const StabilityOptions& o) {
  stability::Settings s;
  s.variants = stability::expand_variants(o.engines, "--engine");
  s.scenario = o.scenario.resolve();
  s.options = parse_engine_options(o.engine_options);
  if (o.jobs < 0) throw InputError(fmt::format("--jobs {}: must be >= 1", o.jobs));
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  s.jobs = o.jobs > 0 ? static_cast<std::size_t>(o.jobs) : cores;
  if (!o.out.empty()) stability::check_out(o.out, "--out");
  stability::check_options(s);
  const std::vector<stability::VariantResult> results = stability::run_searches(s);
  if (!o.out.empty()) stability::write_results(o.out, s.scenario, results);
  if (o.json) {
    std::cout << stability::results_json(s.scenario, results).dump(2) << "\n";
  } else {
    std::cout << stability::results_table(s.scenario, results);
  }
  // A refusal of every variant is bad input (like `run`); a failed search a
  // failure.
  const bool failed = std::any_of(results.begin(), results.end(),
                                  [](const auto& r) { return r.status == "failed"; });
  const bool all_refused = std::all_of(results.begin(), results.end(),
                                       [](const auto& r) { return r.status == "refused"; });
  if (all_refused) return 2;
  return failed ? 1 : 0;
}

}  // namespace modalbench::cli
