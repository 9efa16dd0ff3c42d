// The report's precision section (bench/report/sections_precision.cc) on a
// sweep with a float engine: the table, the figure and the finding of where
// float rounding takes over, computed from the sweep.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "engines/registry.h"
#include "tests/engines/precision.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;

// The first registered variant that declares float precision, or "".
std::string float_variant() {
  for (const auto& ev : modalbench::all_variants()) {
    if (modalbench::testing::declared_precision(ev) == modalbench::testing::Precision::kFloat &&
        ev.variant->order == 1) {
      return ev.full_name();
    }
  }
  return "";
}

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// box2d:step beside ode:step on 2 s of `paper` at dt 1e-3, 1e-4 and 1e-5:
// measured, Box2D's RMS theta error is 1.0, 0.95 and 7.2 times ODE's, so
// float rounding takes over at 1e-5 (at 3e-5: 3.1 times).
TEST(PrecisionSectionTest, FloatEngineErrorFloorAndWhereRoundingTakesOver) {
  const std::string f = float_variant();
  if (f.empty()) GTEST_SKIP() << "no float engine compiled in";
  const fs::path dir = modalbench::testing::fresh_test_dir("modalbench-precision-section");
  const fs::path sweep = dir / "sweep";
  const fs::path out = dir / "report";
  ASSERT_EQ(shell(fmt::format("'{}' sweep --engines '{},ode:step' --scenarios paper --dt "
                              "1e-3,1e-4,1e-5 --duration 2 --jobs 2 --out '{}' >'{}' 2>&1",
                              MODALBENCH_CLI, f, sweep.string(), (dir / "sweep.log").string())),
            0)
      << modalbench::testing::read_text(dir / "sweep.log");
  ASSERT_EQ(shell(fmt::format("'{}' report '{}' --out '{}' >'{}' 2>&1", MODALBENCH_CLI,
                              sweep.string(), out.string(), (dir / "report.log").string())),
            0)
      << modalbench::testing::read_text(dir / "report.log");
  const std::string readme = modalbench::testing::read_text(out / "README.md");
  EXPECT_NE(readme.find("## Float against double"), std::string::npos);
  EXPECT_NE(readme.find(fmt::format("{} (float): float rounding takes over at dt = 1e-05 s", f)),
            std::string::npos)
      << readme.substr(readme.find("## Float against double"), 3000);
  EXPECT_TRUE(fs::exists(out / "figures" / "precision.png"));
  const std::string csv = modalbench::testing::read_text(out / "data" / "precision.csv");
  EXPECT_NE(csv.find(fmt::format("{},float,", f)), std::string::npos) << csv;
  EXPECT_NE(csv.find("ode:step,double,"), std::string::npos) << csv;
  fs::remove_all(dir);
}

}  // namespace
