// The benchmark comparison: both runs' modalbench-bench JSONs, their context
// and the time per step, reported and never judged.
#include <algorithm>
#include <set>

#include <fmt/format.h>

#include "bench/compare/internal.h"

namespace modalbench::compare::detail {

void compare_benchmark_context(Comparison& c, const BenchmarkResults& before,
                               const BenchmarkResults& after) {
  std::set<std::string> keys;
  for (const auto& [k, v] : before.context) keys.insert(k);
  for (const auto& [k, v] : after.context) keys.insert(k);
  for (const std::string& k : keys) {
    if (k == "date" || k == "load_avg") continue;  // differ on every run
    auto value = [&k](const BenchmarkResults& b) {
      const auto it = b.context.find(k);
      return it == b.context.end() ? std::string("-") : it->second;
    };
    c.versions.push_back({"benchmark " + k, value(before), value(after)});
  }
}

void compare_timing(Comparison& c, const BenchmarkResults& before, const BenchmarkResults& after) {
  // Two variants compared: the before variant's benchmarks against the
  // after variant's of the same kind, scenario and dt (no floor: it is neither's).
  const bool two_variants = !c.variant_before.empty();
  auto same = [&](const BenchmarkTiming& tb, const BenchmarkTiming& ta) {
    if (!two_variants) return ta.name == tb.name;
    return tb.subject == c.variant_before && ta.subject == c.variant_after && ta.kind == tb.kind &&
           ta.scenario == tb.scenario &&
           ta.name.substr(ta.name.find(ta.subject) + ta.subject.size()) ==
               tb.name.substr(tb.name.find(tb.subject) + tb.subject.size());
  };
  for (const BenchmarkTiming& tb : before.timings) {
    if (tb.kind != "step" && tb.kind != "step_readback" && tb.kind != "engine_step" &&
        (tb.kind != "floor" || two_variants)) {
      continue;
    }
    for (const BenchmarkTiming& ta : after.timings) {
      if (!same(tb, ta)) continue;
      TimingChange t;
      t.name = two_variants ? fmt::format("{} vs {}", tb.name, ta.name) : tb.name;
      t.before_ns = tb.ns_per_step;
      t.after_ns = ta.ns_per_step;
      t.change_ns = t.after_ns - t.before_ns;
      t.relative = relative_change(t.before_ns, t.after_ns);
      t.error = !tb.error.empty()   ? "before: " + tb.error
                : !ta.error.empty() ? "after: " + ta.error
                                    : "";
      c.timing.push_back(t);
    }
  }
  std::stable_sort(
      c.timing.begin(), c.timing.end(), [](const TimingChange& a, const TimingChange& b) {
        return change_decades(a.before_ns, a.after_ns) > change_decades(b.before_ns, b.after_ns);
      });
}

}  // namespace modalbench::compare::detail
