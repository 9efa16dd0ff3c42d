#include "bench/sweep/merge.h"

#include <unistd.h>

#include <filesystem>

#include <fmt/format.h>

#include "bench/common/folder_lock.h"
#include "bench/common/output_folder.h"
#include "bench/common/process.h"
#include "bench/records/json.h"
#include "bench/sweep/spec.h"
#include "bench/sweep/summary.h"
#include "core/error.h"

namespace modalbench::sweep {

namespace fs = std::filesystem;

void merge(const std::vector<std::string>& inputs, const std::string& out_dir) {
  if (inputs.empty()) throw InputError("merge: name the results folders to merge");
  std::vector<Manifest> shards;
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (!fs::is_directory(in, ec)) {
      throw InputError(fmt::format("{}: is not a folder (give the shards' results folders)", in));
    }
    refuse_if_locked(in);  // a shard a sweep is still writing is not whole yet
    shards.push_back(read_manifest(fs::path(in) / "manifest.json"));
    if (to_json(shards.back().inputs) != to_json(shards.front().inputs)) {
      throw InputError(
          fmt::format("{}: its sweep has other inputs than {}'s: only shards of one sweep merge",
                      in, inputs.front()));
    }
  }
  // Built beside --out and renamed onto it at the end: a merge that fails
  // (a full disk, a damaged shard) leaves nothing and can be run again, and
  // an earlier merge there is replaced only when the new one is whole.
  fs::path out = fs::path(out_dir).lexically_normal();
  if (out.filename().empty() && out.has_parent_path()) out = out.parent_path();
  std::error_code ec;
  refuse_if_locked(out);
  // One writer per results folder: --out is locked (made if new) before it
  // is checked; the lock file moves into the merged folder before it is
  // renamed into place, so that folder is locked from its first moment.
  if (out.has_parent_path()) fs::create_directories(out.parent_path(), ec);
  check_output_folder(out_dir, "merge");
  FolderLock lock(out, "merge");
  OutputFolder staging(out_dir, "merge");
  const Spec& spec = shards.front().inputs;
  const std::vector<Job> jobs = job_matrix(spec);
  std::vector<std::string> damaged;
  for (const Job& job : jobs) {
    for (const std::string& in : inputs) {
      const fs::path from = fs::path(in) / job.folder;
      std::string why;
      if (job_done(from, job, why)) {
        fs::copy(from, staging.path() / job.folder, fs::copy_options::recursive);
        break;
      }
      if (why != "not run") damaged.push_back(fmt::format("{}: {}", from.string(), why));
    }
  }

  // The shards' provenance where they agree, else "mixed (see shards)";
  // the merge's own machine and binary apart from it.
  Manifest m = manifest(spec, "", shards.front().engines, shards.front().variants);
  m.merged_on = m.provenance;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    m.shards.push_back({inputs[i], shards[i].provenance, shards[i].shard});
  }
  for (auto field :
       {&Provenance::modalbench_version, &Provenance::git_commit, &Provenance::compiler,
        &Provenance::build_type, &Provenance::cxx_flags, &Provenance::cpu}) {
    const std::string& first = shards.front().provenance.*field;
    bool agree = true;
    for (const Manifest& shard : shards) agree = agree && shard.provenance.*field == first;
    m.provenance.*field = agree ? first : "mixed (see shards)";
  }
  m.provenance.date = shards.front().provenance.date;
  m.merged_from = inputs;
  write_json((staging.path() / "manifest.json").string(), to_json(m));
  write_summary(jobs, staging.path(), shards.front().variants);
  lock.move_into(staging.path());
  try {
    staging.commit();
  } catch (...) {
    lock.move_back(staging.path());
    throw;
  }
  for (const std::string& d : damaged) {
    fmt::print(stderr, "merge: left out (not run in the summary): {}\n", d);
  }
}

}  // namespace modalbench::sweep
