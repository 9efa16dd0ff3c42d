#include "bench/report/folder.h"

#include <unistd.h>

#include <fmt/format.h>

#include "bench/common/output_file.h"
#include "core/error.h"

namespace modalbench::report {

namespace fs = std::filesystem;

ReportFolder::ReportFolder(const fs::path& out) : out_(out.lexically_normal()) {
  // "report/" names the folder "report".
  if (out_.filename().empty() && out_.has_parent_path()) out_ = out_.parent_path();
  std::error_code ec;
  if (fs::exists(out_, ec)) {
    if (!fs::is_directory(out_, ec)) {
      throw InputError(fmt::format("--out {}: is a file, not a folder", out_.string()));
    }
    const bool empty = fs::directory_iterator(out_, ec) == fs::directory_iterator();
    if (!empty && !fs::exists(out_ / "report.json")) {
      throw InputError(fmt::format(
          "--out {}: holds files but no report (no report.json): choose an empty or new folder",
          out_.string()));
    }
  }
  const fs::path parent = out_.has_parent_path() ? out_.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    throw InputError(
        fmt::format("--out {}: its folder {} does not exist", out_.string(), parent.string()));
  }
  // What an earlier, killed report left beside it goes first.
  remove_stale_staging(out_, "partial");
  remove_stale_staging(out_, "old");
  temp_ = staging_path(out_, "partial");
  fs::remove_all(temp_);
  for (const char* sub : {"data", "plots", "figures"}) fs::create_directories(temp_ / sub);
}

ReportFolder::~ReportFolder() {
  std::error_code ec;
  if (!committed_) fs::remove_all(temp_, ec);
}

void ReportFolder::commit() {
  std::error_code ec;
  fs::path old;
  if (fs::exists(out_, ec)) {
    old = staging_path(out_, "old");
    fs::remove_all(old);
    fs::rename(out_, old);
  }
  fs::rename(temp_, out_);
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace modalbench::report
