#include "bench/sweep/merge.h"

#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "bench/common/json.h"
#include "bench/sweep/spec.h"
#include "bench/sweep/summary.h"
#include "core/error.h"

namespace modalbench::sweep {

namespace fs = std::filesystem;

void merge(const std::vector<std::string>& inputs, const std::string& out_dir) {
  if (inputs.empty()) throw InputError("merge: name the results folders to merge");
  std::optional<Json> first;
  for (const std::string& in : inputs) {
    const auto m = read_json((fs::path(in) / "manifest.json").string());
    if (!m) throw InputError(fmt::format("{}: no sweep manifest.json here", in));
    if (first && (*m)["inputs"] != (*first)["inputs"]) {
      throw InputError(
          fmt::format("{}: its sweep has other inputs than {}'s: only shards of one "
                      "sweep merge",
                      in, inputs.front()));
    }
    if (!first) first = m;
  }
  const fs::path out(out_dir);
  if (fs::exists(out / "manifest.json")) {
    throw InputError(fmt::format("--out {}: holds results already: choose a new folder", out_dir));
  }
  fs::create_directories(out);
  const Spec spec = spec_from_json((*first)["inputs"]);
  const std::vector<Job> jobs = job_matrix(spec);
  for (const std::string& in : inputs) {
    for (const Job& job : jobs) {
      const fs::path from = fs::path(in) / job.folder;
      if (!fs::exists(from / "status.json") || fs::exists(out / job.folder)) continue;
      fs::copy(from, out / job.folder, fs::copy_options::recursive);
    }
  }
  Json m = manifest(spec, "", (*first)["engines"]);
  m["merged_from"] = inputs;
  write_json((out / "manifest.json").string(), m);
  write_summary(jobs, out);
}

}  // namespace modalbench::sweep
