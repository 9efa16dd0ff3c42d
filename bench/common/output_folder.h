// The one rule for every output folder a command writes (report --out,
// merge --out, compare --out, frf --out, stability --out, sweep
// --stability): it is built beside its target and renamed into place only
// when whole; an existing folder is used only if it is empty or is an
// earlier output of the same kind holding nothing but what the tool wrote
// there, unchanged; the old results go only after the new ones are in
// place, and a failure at any point leaves them as they were.
//
// What the tool wrote is in the folder's marker (kOutputMarker): its kind
// and every folder and file, with each file's size and hash, so that a file
// added or edited since is found and the folder refused.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace modalbench {

/// Why the existing `folder` is no output of `kind` ("" for any kind) as the
/// tool wrote it: the first thing in it, in name order, that the marker does
/// not list or that changed ("holds notes.txt, which ..."); "" when it is
/// one, or is empty.
std::string output_folder_conflict(const std::filesystem::path& folder, std::string_view kind);

/// `out` as a target folder: trailing '/' dropped. Throws InputError naming
/// `option` when it names no folder of its own ('.', '..', ''), its parent
/// folder does not exist, it is something other than a folder, or it holds
/// what output_folder_conflict finds.
std::filesystem::path check_output_folder(const std::string& out, std::string_view kind,
                                          std::string_view option = "--out");

/// An output folder of `kind` being built beside its target: checked
/// (check_output_folder) and staged at construction; removed unless
/// committed.
class OutputFolder {
 public:
  OutputFolder(const std::string& out, std::string kind, std::string option = "--out");
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  /// The folder being built.
  const std::filesystem::path& path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }

  /// Writes the marker, then puts the folder in place: onto an absent or
  /// empty target, or, for an earlier output of its kind, by moving that
  /// aside, renaming this one in and removing the old one. Throws InputError
  /// (nothing changed) if the target holds anything else by now. For the
  /// tests, MODALBENCH_TEST_FAULT=output=build or output=swap makes it fail
  /// before the folder is whole or once the old one is moved aside.
  void commit();

 private:
  std::filesystem::path target_, temp_;
  std::string kind_, option_;
  bool committed_ = false;
};

}  // namespace modalbench
