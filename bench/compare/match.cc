// Matching the two runs' jobs: by variant, scenario and dt, then by their
// parameters, so that only jobs that simulated the same system compare.
#include <map>
#include <set>
#include <tuple>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/compare/internal.h"

namespace modalbench::compare::detail {

namespace {

// The names of the parameters that differ between two systems, in order of
// name, then "duration".
std::vector<std::string> differing(const JobSystem& a, const JobSystem& b) {
  const auto va = parameter_values(a.parameters, a.initial);
  const auto vb = parameter_values(b.parameters, b.initial);
  std::set<std::string> names;
  for (std::size_t i = 0; i < va.size(); ++i) {
    if (va[i].second != vb[i].second) names.insert(va[i].first);
  }
  std::vector<std::string> out(names.begin(), names.end());
  if (a.duration != b.duration) out.push_back("duration");
  return out;
}

using Key = std::tuple<std::string, std::string, std::string, double>;

// Two variants compared match their jobs by scenario and dt alone (each run
// holds only its variant's rows).
Key key_of(const SummaryRow& row, const Run& run) {
  if (!run.variant.empty()) return Key{"", "", row.scenario, row.dt};
  return Key{row.engine, row.variant, row.scenario, row.dt};
}

// Why a job of one run has no match in `other`.
std::string unmatched_why(const Run& other) {
  if (other.variant.empty()) return "not in the other run's matrix";
  return fmt::format("{} has no job of this scenario and dt", other.variant);
}

}  // namespace

std::vector<JobPair> match_jobs(Comparison& c, const Run& before, const Run& after) {
  std::map<Key, const SummaryRow*> in_after;
  for (const SummaryRow& row : after.summary) in_after[key_of(row, after)] = &row;
  std::set<Key> seen;
  std::vector<JobPair> pairs;
  for (const SummaryRow& row : before.summary) {
    const Key k = key_of(row, before);
    seen.insert(k);
    const auto it = in_after.find(k);
    const JobId id = job_id(row);
    if (it == in_after.end()) {
      c.only.push_back({id, "before", row.status, unmatched_why(after)});
      continue;
    }
    const SummaryRow& other = *it->second;
    const auto pb = before.systems.find(row.folder);
    const auto pa = after.systems.find(other.folder);
    if (pb != before.systems.end() && pa != after.systems.end()) {
      const std::vector<std::string> diff = differing(pb->second, pa->second);
      if (!diff.empty()) {
        const std::string why =
            fmt::format("its parameters differ from the other run's: {}", fmt::join(diff, ", "));
        c.only.push_back({id, "before", row.status, why});
        c.only.push_back({id, "after", other.status, why});
        continue;
      }
    }
    pairs.emplace_back(&row, &other);
  }
  for (const SummaryRow& row : after.summary) {
    if (seen.count(key_of(row, after)) == 0) {
      c.only.push_back({job_id(row), "after", row.status, unmatched_why(before)});
    }
  }
  return pairs;
}

}  // namespace modalbench::compare::detail
