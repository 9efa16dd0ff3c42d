// The report folder: built beside its destination and renamed into place,
// so that a reader never finds half a report; an old report is replaced
// whole, and a folder holding anything else is refused.
#pragma once

#include <filesystem>

namespace modalbench::report {

class ReportFolder {
 public:
  /// Checks `out` (a report's folder, empty, or absent, in a folder that
  /// exists) and creates the temporary beside it, with data/, plots/ and
  /// figures/. Throws InputError naming --out otherwise.
  explicit ReportFolder(const std::filesystem::path& out);
  /// Removes the temporary unless committed.
  ~ReportFolder();
  ReportFolder(const ReportFolder&) = delete;
  ReportFolder& operator=(const ReportFolder&) = delete;

  /// The folder being built.
  const std::filesystem::path& temp() const { return temp_; }

  /// Renames the temporary onto `out`, replacing an earlier report.
  void commit();

 private:
  std::filesystem::path out_, temp_;
  bool committed_ = false;
};

}  // namespace modalbench::report
