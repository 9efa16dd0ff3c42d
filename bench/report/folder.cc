#include "bench/report/folder.h"

namespace modalbench::report {

namespace fs = std::filesystem;

ReportFolder::ReportFolder(const fs::path& out) : folder_(out.string(), "report") {
  for (const char* sub : {"data", "plots", "figures"}) fs::create_directories(temp() / sub);
}

}  // namespace modalbench::report
