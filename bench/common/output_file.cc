#include "bench/common/output_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include "core/error.h"
#include "core/parse.h"

namespace modalbench {

namespace {

// Whether a folder named like a staging folder is one: empty (made, then
// killed at once) or carrying the staging marker that StagingFolder writes
// first. A folder of the user's that happens to bear such a name is kept.
bool is_staging_folder(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_empty(folder, ec) && !ec) return true;
  const fs::path marker = folder / kOutputMarker;
  if (!fs::is_regular_file(fs::symlink_status(marker, ec))) return false;
  std::ifstream in(marker);
  std::string first, second;
  std::getline(in, first);
  std::getline(in, second);
  return first == kMarkerFirstLine && second.starts_with("building ");
}

// What killed processes left in `folder`: each "<prefix><pid>" whose
// process is gone (a live one is another run's, ours is in use).
std::vector<std::filesystem::path> left_by_dead(const std::filesystem::path& folder,
                                                const std::string& prefix) {
  namespace fs = std::filesystem;
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with(prefix)) continue;
    const std::string pid_text = name.substr(prefix.size());
    if (pid_text.empty() || pid_text.size() > 9 ||
        pid_text.find_first_not_of("0123456789") != std::string::npos) {
      continue;  // not a pid
    }
    const long pid = std::stol(pid_text);
    if (pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH) out.push_back(entry.path());
  }
  return out;
}

// Removes what killed processes left in `folder` under `prefix` that is a
// temporary file or a staging folder.
void remove_left_by_dead(const std::filesystem::path& folder, const std::string& prefix) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const fs::path& path : left_by_dead(folder, prefix)) {
    const fs::file_status st = fs::symlink_status(path, ec);
    if (fs::is_regular_file(st) || (fs::is_directory(st) && is_staging_folder(path))) {
      fs::remove_all(path, ec);
    }
  }
}

// The longest pid a name leaves room for (pid_max is at most 2^22).
constexpr std::size_t kPidDigits = 10;

// The prefix of the temporaries of `path`'s file: "<name>.tmp-".
std::string temporary_prefix(const std::filesystem::path& path) {
  return fitting_name(path.filename().string(), kMaxNameBytes - 5 - kPidDigits) + ".tmp-";
}

// The prefix of the staging folders of `target`: ".<name>.<kind>-".
std::string staging_prefix(const std::filesystem::path& target, std::string_view kind) {
  const std::size_t room = kMaxNameBytes - 3 - kind.size() - kPidDigits;
  return fmt::format(".{}.{}-", fitting_name(target.filename().string(), room), kind);
}

std::filesystem::path parent_of(const std::filesystem::path& target) {
  return target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
}

}  // namespace

std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash) {
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

std::string fitting_name(const std::string& name, std::size_t max_bytes) {
  if (name.size() <= max_bytes) return name;
  // "~" and 16 hex digits of the whole name keep two long names apart.
  return fmt::format("{}~{:016x}", name.substr(0, max_bytes - 17), fnv1a(name));
}

OutputFile::OutputFile(std::string path, std::string option) : path_(std::move(path)) {
  namespace fs = std::filesystem;
  const fs::path target(path_);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw InputError(
        fmt::format("{} {}: folder '{}' does not exist", option, path_, folder.string()));
  }
  if (fs::is_directory(target, ec)) {
    throw InputError(fmt::format("{} {}: is a folder; give a file name", option, path_));
  }
  // A FIFO or a device would be replaced by the rename.
  if (const std::string kind = non_regular_file_kind(path_); !kind.empty()) {
    throw InputError(
        fmt::format("{} {}: is {}, not a file: give a file name", option, path_, kind));
  }
  // A writer killed before its commit ran no destructor to remove its temporary.
  const std::string prefix = temporary_prefix(target);
  remove_left_by_dead(folder, prefix);
  temp_ = (folder / fmt::format("{}{}", prefix, ::getpid())).string();
  // An unnamed file vanishes with a writer killed before its commit; a file
  // system without them (or no /proc to name one by) gets the named temporary.
  const int fd = fs::exists("/proc/self/fd", ec)
                     ? ::open(folder.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666)
                     : -1;
  if (fd >= 0) {
    unnamed_ = true;
    file_ = ::fdopen(fd, "wb");
    if (file_ == nullptr) {
      const int error = errno;
      ::close(fd);
      errno = error;
    }
  } else {
    file_ = std::fopen(temp_.c_str(), "wb");
  }
  if (file_ == nullptr) {
    throw InputError(fmt::format("{} {}: cannot write in '{}' ({})", option, path_, folder.string(),
                                 std::strerror(errno)));
  }
}

OutputFile::~OutputFile() {
  if (file_ != nullptr) {
    std::fclose(file_);
    if (!unnamed_) std::remove(temp_.c_str());
  }
}

void OutputFile::write(std::string_view text) {
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) {
    throw std::runtime_error(fmt::format("writing {}: {}", temp_, std::strerror(errno)));
  }
}

void OutputFile::commit() {
  bool written = std::fflush(file_) == 0;
  if (written && unnamed_) {
    // Named beside the target only now, for the rename that replaces it whole.
    std::remove(temp_.c_str());
    const std::string self = fmt::format("/proc/self/fd/{}", ::fileno(file_));
    written = ::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, temp_.c_str(), AT_SYMLINK_FOLLOW) == 0;
  }
  written = std::fclose(file_) == 0 && written;
  file_ = nullptr;
  if (!written || std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    std::remove(temp_.c_str());
    throw std::runtime_error(fmt::format("writing {}: {}", path_, std::strerror(error)));
  }
}

std::filesystem::path staging_path(const std::filesystem::path& target, std::string_view kind) {
  return parent_of(target) / fmt::format("{}{}", staging_prefix(target, kind), ::getpid());
}

void remove_stale_staging(const std::filesystem::path& target, std::string_view kind) {
  remove_left_by_dead(parent_of(target), staging_prefix(target, kind));
}

std::vector<std::filesystem::path> stale_staging(const std::filesystem::path& target,
                                                 std::string_view kind) {
  return left_by_dead(parent_of(target), staging_prefix(target, kind));
}

void write_staging_marker(const std::filesystem::path& folder, std::string_view kind) {
  std::ofstream marker(folder / kOutputMarker);
  marker << kMarkerFirstLine << "\nbuilding " << kind << "\n";
  if (!marker.flush()) {
    throw std::runtime_error(
        fmt::format("writing {}: {}", (folder / kOutputMarker).string(), std::strerror(errno)));
  }
}

StagingFolder::StagingFolder(std::filesystem::path target, std::string_view kind)
    : target_(std::move(target)) {
  remove_stale_staging(target_, kind);
  temp_ = staging_path(target_, kind);
  std::filesystem::remove_all(temp_);
  std::filesystem::create_directories(temp_);
  try {
    write_staging_marker(temp_, kind);
  } catch (...) {
    // No destructor runs for a constructor that throws.
    std::error_code ec;
    std::filesystem::remove_all(temp_, ec);
    throw;
  }
}

StagingFolder::~StagingFolder() {
  std::error_code ec;
  if (!committed_) std::filesystem::remove_all(temp_, ec);
}

void StagingFolder::commit() {
  std::error_code ec;
  std::filesystem::remove(temp_ / kOutputMarker, ec);
  std::filesystem::remove(target_, ec);  // an empty folder given as the target
  std::filesystem::rename(temp_, target_);
  committed_ = true;
}

void StagingFolder::replace() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(target_, ec))) return commit();
  fs::remove(temp_ / kOutputMarker, ec);
  const fs::path old = staging_path(target_, "old");
  fs::rename(target_, old);
  try {
    fs::rename(temp_, target_);
  } catch (...) {
    fs::rename(old, target_, ec);
    throw;
  }
  committed_ = true;
  fs::remove_all(old, ec);
}

}  // namespace modalbench
