// An output file that appears whole or not at all: written to a temporary
// beside the target and renamed over it on commit(), removed if never
// committed (an error, an exception, a kill before commit()). The
// temporary is an unnamed file (O_TMPFILE), which vanishes with its
// process; where the file system has none, a named one that a killed
// writer leaves is removed by the next OutputFile of the same path.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace modalbench {

/// The longest file name Linux file systems take, in bytes.
inline constexpr std::size_t kMaxNameBytes = 255;

/// The marker every folder the tools build carries (bench/common/
/// output_folder.h); its first line is kMarkerFirstLine.
inline constexpr const char* kOutputMarker = ".modalbench-output";
inline constexpr const char* kMarkerFirstLine = "modalbench-output 1";

/// The 64-bit FNV-1a hash of `bytes`, continuing from `hash`.
std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash = 0xcbf29ce484222325ULL);

/// `name` if it has at most `max_bytes` bytes, else its first bytes, "~" and
/// a hash of the whole name, `max_bytes` in all: temporary and staging names
/// built from a legal name stay legal.
std::string fitting_name(const std::string& name, std::size_t max_bytes);

class OutputFile {
 public:
  /// Opens a temporary beside `path`. Throws InputError, naming `option` (how
  /// the user gave the path), when the folder does not exist or cannot be
  /// written.
  explicit OutputFile(std::string path, std::string option = "--out");
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  /// Appends text; throws std::runtime_error on a write failure.
  void write(std::string_view text);

  /// Flushes, closes and renames the temporary onto the path.
  void commit();

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string temp_;
  std::FILE* file_ = nullptr;
  bool unnamed_ = false;  ///< the temporary is an O_TMPFILE, named at commit()
};

/// The folder built beside `target` before it is renamed onto it,
/// ".<name>.<kind>-<pid>" (e.g. "partial"; "old" for an earlier output moved
/// aside), with <name> cut to fit (fitting_name).
std::filesystem::path staging_path(const std::filesystem::path& target, std::string_view kind);

/// Removes what a killed process left beside `target`: every
/// ".<name>.<kind>-<pid>" whose process is gone (a live one is another run's)
/// and that is a staging folder (empty, or with the staging marker).
void remove_stale_staging(const std::filesystem::path& target, std::string_view kind);

/// A folder built beside its destination `target` (staging_path) and
/// renamed onto it by commit(), so that a command that fails leaves nothing
/// half-written and can simply be run again; removed if never committed.
/// Stale folders of killed runs are removed first. The parent of `target`
/// must exist. The folder carries the staging marker until commit().
/// The ".<name>.<kind>-<pid>" beside `target` whose process is gone,
/// whatever they hold.
std::vector<std::filesystem::path> stale_staging(const std::filesystem::path& target,
                                                 std::string_view kind);

/// Writes the marker of a folder being built as `kind` into `folder`.
void write_staging_marker(const std::filesystem::path& folder, std::string_view kind);

class StagingFolder {
 public:
  StagingFolder(std::filesystem::path target, std::string_view kind);
  ~StagingFolder();
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;

  const std::filesystem::path& path() const { return temp_; }
  /// Removes the staging marker and renames the folder onto `target` (which
  /// may be an empty folder; one that holds files is never replaced).
  void commit();
  /// commit(), onto an earlier folder the caller checked is its to replace:
  /// that one is moved aside first and removed only once this one is in
  /// place (put back if the rename fails).
  void replace();

 private:
  std::filesystem::path target_, temp_;
  bool committed_ = false;
};

}  // namespace modalbench
