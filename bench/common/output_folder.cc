#include "bench/common/output_folder.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "bench/common/folder_lock.h"
#include "bench/common/output_file.h"
#include "core/error.h"
#include "core/parse.h"

namespace modalbench {

namespace fs = std::filesystem;

namespace {

// A marker larger than this lists no folder the tools write.
constexpr std::uintmax_t kMaxMarkerBytes = 64u << 20;

// What the marker says the tool wrote at one relative path.
struct Written {
  bool folder = false;
  std::uintmax_t size = 0;
  std::uint64_t hash = 0;
};

struct Marker {
  std::string kind;
  std::map<std::string, Written> entries;  // by relative path, '/'-separated
};

// The hash of a file's bytes, or nullopt when it cannot be read.
std::optional<std::uint64_t> file_hash(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::uint64_t hash = fnv1a("");
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hash = fnv1a(std::string_view(buffer.data(), static_cast<std::size_t>(in.gcount())), hash);
  }
  if (in.bad()) return std::nullopt;
  return hash;
}

// Every entry under `folder` but the top marker and lock file, folders before what they
// hold, in name order: relative path and status (a link is not followed).
void walk(const fs::path& folder, const std::string& prefix,
          std::vector<std::pair<std::string, fs::file_status>>& out) {
  std::vector<std::pair<std::string, fs::file_status>> here;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    // The marker, and the lock a results folder's writer holds (its pid
    // changes with every writer), are the tool's own and never listed.
    if (prefix.empty() && (name == kOutputMarker || name == kFolderLockName)) continue;
    here.emplace_back(name, entry.symlink_status());
  }
  std::sort(here.begin(), here.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [name, st] : here) {
    out.emplace_back(prefix + name, st);
    if (fs::is_directory(st)) walk(folder / name, prefix + name + "/", out);
  }
}

// The marker of `folder`, or nullopt when it has none of the tool's shape.
std::optional<Marker> read_marker(const fs::path& folder) {
  const fs::path path = folder / kOutputMarker;
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (!fs::is_regular_file(st) || fs::file_size(path, ec) > kMaxMarkerBytes) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line != kMarkerFirstLine) return std::nullopt;
  if (!std::getline(in, line) || !line.starts_with("kind ")) return std::nullopt;
  Marker m;
  m.kind = line.substr(5);
  while (std::getline(in, line)) {
    Written w;
    std::string path_text;
    if (line.starts_with("d ")) {
      w.folder = true;
      path_text = line.substr(2);
    } else {
      std::istringstream fields(line);
      std::string tag, hash;
      if (!(fields >> tag >> w.size >> hash) || tag != "f" || hash.size() != 16)
        return std::nullopt;
      w.hash = std::stoull(hash, nullptr, 16);
      fields.get();  // the space before the path
      std::getline(fields, path_text);
    }
    if (path_text.empty()) return std::nullopt;
    m.entries[path_text] = w;
  }
  return m;
}

// Writes the marker of `folder`, an output of `kind`: everything in it.
void write_marker(const fs::path& folder, const std::string& kind) {
  std::vector<std::pair<std::string, fs::file_status>> entries;
  walk(folder, "", entries);
  std::string text = fmt::format("{}\nkind {}\n", kMarkerFirstLine, kind);
  for (const auto& [rel, st] : entries) {
    if (fs::is_directory(st)) {
      text += fmt::format("d {}\n", rel);
    } else {
      const std::optional<std::uint64_t> hash = file_hash(folder / rel);
      if (!hash) throw std::runtime_error(fmt::format("reading {}", (folder / rel).string()));
      text += fmt::format("f {} {:016x} {}\n", fs::file_size(folder / rel), *hash, rel);
    }
  }
  fs::remove(folder / kOutputMarker);  // the staging marker
  OutputFile out((folder / kOutputMarker).string());
  out.write(text);
  out.commit();
}

// Puts back what a killed commit left moved aside: onto the target when
// that is gone, else removed if it is an output as the tool wrote it.
void restore_stale_old(const fs::path& target) {
  std::error_code ec;
  for (const fs::path& old : stale_staging(target, "old")) {
    if (!fs::exists(fs::symlink_status(target, ec))) {
      fs::rename(old, target, ec);
    } else if (fs::is_directory(fs::symlink_status(old, ec)) &&
               output_folder_conflict(old, "").empty()) {
      fs::remove_all(old, ec);
    }
  }
}

// For the tests: MODALBENCH_TEST_FAULT=output=<stage> fails the commit at
// `stage` as a full disk would ("build": before the folder is whole;
// "swap": once the old one is moved aside).
void test_fault(std::string_view stage) {
  const char* fault = std::getenv("MODALBENCH_TEST_FAULT");
  if (fault != nullptr && fault == fmt::format("output={}", stage)) {
    throw std::runtime_error(fmt::format("test fault: output {}", stage));
  }
}

}  // namespace

std::string output_folder_conflict(const fs::path& folder, std::string_view kind) {
  std::vector<std::pair<std::string, fs::file_status>> entries;
  walk(folder, "", entries);
  const std::optional<Marker> marker = read_marker(folder);
  const std::string tool = fmt::format("modalbench {}", kind.empty() ? "output" : kind);
  if (!marker) {
    std::error_code ec;
    if (entries.empty() && !fs::exists(fs::symlink_status(folder / kOutputMarker, ec))) return "";
    return fmt::format("holds {} and is no earlier {}'s output (it has no {} marker)",
                       entries.empty() ? std::string(kOutputMarker) : printable(entries[0].first),
                       tool, kOutputMarker);
  }
  if (!kind.empty() && marker->kind != kind) {
    return fmt::format("is a modalbench {} output, not a {}'s", printable(marker->kind, 40), tool);
  }
  for (const auto& [rel, st] : entries) {
    const auto it = marker->entries.find(rel);
    const std::string shown = printable(rel);
    if (it == marker->entries.end())
      return fmt::format("holds {}, which {} did not write", shown, tool);
    const Written& w = it->second;
    if (w.folder != fs::is_directory(st) || (!w.folder && !fs::is_regular_file(st))) {
      return fmt::format("holds {}, which {} wrote as another kind of file", shown, tool);
    }
    if (w.folder) continue;
    std::error_code ec;
    if (fs::file_size(folder / rel, ec) != w.size || file_hash(folder / rel) != w.hash) {
      return fmt::format("holds {}, changed since {} wrote it", shown, tool);
    }
  }
  return "";
}

namespace {

// output_folder_conflict, with a folder that cannot be read as its conflict.
std::string readable_conflict(const fs::path& folder, std::string_view kind) {
  try {
    return output_folder_conflict(folder, kind);
  } catch (const fs::filesystem_error& e) {
    return fmt::format("cannot be read ({})", e.code().message());
  }
}

}  // namespace

fs::path check_output_folder(const std::string& out, std::string_view kind,
                             std::string_view option) {
  fs::path target = fs::path(out).lexically_normal();
  if (target.filename().empty() && target.has_parent_path()) target = target.parent_path();
  const std::string shown = printable(out);
  const std::string name = target.filename().string();
  if (out.empty() || name.empty() || name == "." || name == "..") {
    throw InputError(
        fmt::format("{} '{}': name a folder of its own (not '', '.' or '..')", option, shown));
  }
  std::error_code ec;
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    throw InputError(fmt::format("{} {}: its folder {} does not exist", option, shown,
                                 printable(parent.string())));
  }
  const fs::file_status st = fs::symlink_status(target, ec);
  if (!fs::exists(st)) return target;
  if (fs::is_symlink(st)) {
    throw InputError(fmt::format(
        "{} {}: is a symbolic link; give the folder itself (a new, empty or earlier {} one)",
        option, shown, kind));
  }
  if (!fs::is_directory(st)) {
    throw InputError(
        fmt::format("{} {}: is a file, not a folder; give a new or empty folder", option, shown));
  }
  const std::string conflict = readable_conflict(target, kind);
  if (!conflict.empty()) {
    throw InputError(
        fmt::format("{} {}: {}: refused, nothing replaced (give a new or empty folder, or "
                    "an earlier modalbench {} output as it was written)",
                    option, shown, conflict, kind));
  }
  return target;
}

OutputFolder::OutputFolder(const std::string& out, std::string kind, std::string option)
    : target_(check_output_folder(out, kind, option)),
      kind_(std::move(kind)),
      option_(std::move(option)) {
  restore_stale_old(target_);
  remove_stale_staging(target_, "partial");
  temp_ = staging_path(target_, "partial");
  fs::remove_all(temp_);
  fs::create_directory(temp_);
  try {
    write_staging_marker(temp_, kind_);
  } catch (...) {
    // No destructor runs for a constructor that throws.
    std::error_code ec;
    fs::remove_all(temp_, ec);
    throw;
  }
}

OutputFolder::~OutputFolder() {
  std::error_code ec;
  if (!committed_) fs::remove_all(temp_, ec);
}

void OutputFolder::commit() {
  test_fault("build");
  write_marker(temp_, kind_);
  std::error_code ec;
  fs::path old;
  const fs::file_status st = fs::symlink_status(target_, ec);
  if (fs::is_directory(st) && !fs::is_empty(target_, ec)) {
    // Checked again once moved aside, where nothing else writes it: what
    // came in since the start is refused and put back.
    old = staging_path(target_, "old");
    fs::rename(target_, old);
    const std::string conflict = readable_conflict(old, kind_);
    if (!conflict.empty()) {
      fs::rename(old, target_);
      throw InputError(fmt::format("{} {}: {}: refused, nothing replaced", option_,
                                   printable(target_.string()), conflict));
    }
  }
  try {
    test_fault("swap");
    fs::rename(temp_, target_);
  } catch (...) {
    if (!old.empty()) fs::rename(old, target_, ec);
    throw;
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace modalbench
