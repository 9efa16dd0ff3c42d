// The report folder: built beside its destination and renamed into place,
// so that a reader never finds half a report; an earlier report is replaced
// whole, and a folder holding anything else is refused (the rule of
// bench/common/output_folder.h).
#pragma once

#include <filesystem>
#include <string>

#include "bench/common/output_folder.h"

namespace modalbench::report {

class ReportFolder {
 public:
  /// Checks `out` (an earlier report's folder as it wrote it, empty, or
  /// absent, in a folder that exists) and creates the temporary beside it,
  /// with data/, plots/ and figures/. Throws InputError naming --out
  /// otherwise.
  explicit ReportFolder(const std::filesystem::path& out);

  /// The folder being built.
  const std::filesystem::path& temp() const { return folder_.path(); }

  /// Puts the report in place, replacing an earlier report.
  void commit() { folder_.commit(); }

 private:
  OutputFolder folder_;
};

}  // namespace modalbench::report
