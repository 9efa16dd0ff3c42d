// The report's "Versions of one engine" section (bench/report/versions.cc)
// on a fixture sweep with MuJoCo's jobs copied as a second version of it
// (tests/report/versions_fixture.h): copies the same to every digit read
// the same to the files' resolution, a change within one unit of the last
// digit is below resolution, a real one is found with its size; the section
// is absent without two versions. And timings measured by an engine's
// driver marked in the report's and `modalbench timing`'s tables.
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/report/versions_fixture.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using modalbench::testing::read_json_file;
using modalbench::testing::read_text;
using modalbench::testing::run_command;

const fs::path kBench = fs::path(MODALBENCH_SOURCE_DIR) / "tests/report/data/report_bench.json";

class VersionsTest : public modalbench::testing::VersionsSweepTest {
 protected:
  VersionsTest() : VersionsSweepTest("modalbench-versions-test") {}

  fs::path copy_of(const std::string& name) const {
    fs::copy(shared_ / name, dir_ / name, fs::copy_options::recursive);
    return dir_ / name;
  }

  modalbench::testing::CommandResult cli(const std::string& args) const {
    return run_command(MODALBENCH_CLI, args, dir_);
  }

  // The report of `results` (and `bench`) into dir_/report: its README.md.
  std::string report(const fs::path& results, const fs::path& bench = {}) const {
    const auto r = cli(fmt::format("report '{}' {} --out '{}'", results.string(),
                                   bench.empty() ? "" : fmt::format("--bench '{}'", bench.string()),
                                   (dir_ / "report").string()));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return read_text(dir_ / "report" / "README.md");
  }

  Json versions() const { return read_json_file(dir_ / "report" / "report.json")["versions"]; }
};

// The pair of `variant` in report.json's versions, and its job.
const Json& pair_of(const Json& versions, const std::string& variant) {
  for (const Json& p : versions) {
    if (p.at("a") == "mujoco:" + variant) return p;
  }
  throw std::runtime_error("no pair of " + variant);
}
const Json& job_of(const Json& pair, const std::string& scenario, double dt) {
  for (const Json& j : pair.at("jobs")) {
    if (j.at("scenario") == scenario && j.at("dt").get<double>() == dt) return j;
  }
  throw std::runtime_error("no job " + scenario);
}

TEST_F(VersionsTest, TheSameToEveryDigitIsTheSameToTheFilesResolution) {
  const std::string readme = report(shared_ / "sweep");
  ASSERT_NE(readme.find("## Versions of one engine"), std::string::npos);
  EXPECT_NE(readme.find("mujoco 2.2.2, mujoco3 3.3.8"), std::string::npos);
  EXPECT_NE(readme.find("mujoco:euler and mujoco3:euler: the same to the files' resolution (10 "
                        "significant digits) on every one of the 4 jobs compared"),
            std::string::npos)
      << readme.substr(readme.find("## Versions of one engine"), 3000);
  const Json v = versions();
  ASSERT_EQ(v.size(), 2u);  // euler and rk4
  for (const Json& p : v) {
    EXPECT_EQ(p.at("family"), "mujoco");
    EXPECT_EQ(p.at("engine_version"), Json::array({"2.2.2", "3.3.8"}));
    EXPECT_EQ(p.at("trajectory_digits"), 10);
    ASSERT_EQ(p.at("jobs").size(), 4u);  // paper and damped at 1e-2 and 1e-3
    for (const Json& j : p.at("jobs")) {
      EXPECT_TRUE(j.at("same_to_resolution").get<bool>()) << j.dump();
      EXPECT_EQ(j.at("max_difference").at("theta").get<double>(), 0.0);
      // 2 s: every step's row at 1e-2, every other step's at 1e-3.
      EXPECT_EQ(j.at("rows").get<int>(), j.at("dt").get<double>() == 1e-2 ? 201 : 1001);
      EXPECT_EQ(j.at("rms_theta_vs_nonlinear").at(0), j.at("rms_theta_vs_nonlinear").at(1));
      EXPECT_EQ(j.at("numerical_damping").is_null(), j.at("scenario") == "paper") << j.dump();
    }
  }
  EXPECT_EQ(job_of(pair_of(v, "euler"), "paper", 1e-3).at("steps_per_row"), 2);
}

TEST_F(VersionsTest, AChangeIsFoundAndOneWithinTheRoundingIsBelowResolution) {
  const fs::path sweep = copy_of("sweep");
  modalbench::testing::perturb_theta(sweep / "mujoco3-euler__paper__dt0.001", 500, 1e-6);
  modalbench::testing::nudge_last_digit(sweep / "mujoco3-rk4__damped__dt0.01", 3);
  const std::string readme = report(sweep);
  const std::string section = readme.substr(readme.find("## Versions of one engine"), 4000);
  EXPECT_NE(section.find("mujoco:euler and mujoco3:euler: they differ beyond the files' "
                         "resolution on 1 of the 4 jobs compared (paper at dt 0.001); the "
                         "largest, on paper at dt 0.001 s: theta by 1.000e-06 rad"),
            std::string::npos)
      << section;
  EXPECT_NE(section.find("mujoco:rk4 and mujoco3:rk4: the same to the files' resolution"),
            std::string::npos)
      << section;
  EXPECT_NE(section.find("below resolution"), std::string::npos) << section;

  const Json v = versions();
  const Json& moved = job_of(pair_of(v, "euler"), "paper", 1e-3);
  EXPECT_NEAR(moved.at("max_difference").at("theta").get<double>(), 1e-6, 1e-15);
  EXPECT_FALSE(moved.at("below_resolution").at("theta").get<bool>());
  EXPECT_TRUE(moved.at("below_resolution").at("x").get<bool>());
  EXPECT_EQ(moved.at("max_difference").at("x").get<double>(), 0.0);
  const Json& nudged = job_of(pair_of(v, "rk4"), "damped", 1e-2);
  EXPECT_GT(nudged.at("max_difference").at("theta").get<double>(), 0.0);
  EXPECT_LE(nudged.at("max_difference").at("theta").get<double>(),
            nudged.at("resolution").at("theta").get<double>());
  EXPECT_TRUE(nudged.at("same_to_resolution").get<bool>());
}

TEST_F(VersionsTest, NoSectionWithoutTwoVersionsOfOneEngine) {
  const std::string readme = report(shared_ / "plain");
  EXPECT_EQ(readme.find("Versions of one engine"), std::string::npos);
  EXPECT_TRUE(versions().empty());
}

// report_bench.json with mujoco:euler's per-step benchmarks copied as
// mujoco3:euler's, carrying modalbench-bench's driver_timed counter.
fs::path driver_bench(const fs::path& dir) {
  Json b = read_json_file(kBench);
  Json added = Json::array();
  for (Json x : b["benchmarks"]) {
    const std::string name = x["name"].get<std::string>();
    for (const char* kind : {"step/", "step_readback/", "engine_step/"}) {
      const std::string prefix = std::string(kind) + "mujoco:euler/";
      if (name.rfind(prefix, 0) != 0) continue;
      Json c = x;
      const std::string tail = name.substr(prefix.size());
      c["name"] = std::string(kind) + "mujoco3:euler/" + tail;
      const std::string run = x.contains("run_name") ? x["run_name"].get<std::string>() : name;
      c["run_name"] = std::string(kind) + "mujoco3:euler/" + run.substr(prefix.size());
      c["driver_timed"] = 1.0;
      added.push_back(c);
    }
  }
  for (const Json& c : added) b["benchmarks"].push_back(c);
  const fs::path out = dir / "driver_bench.json";
  modalbench::testing::write_json_file(out, b);
  return out;
}

TEST_F(VersionsTest, DriverTimedBenchmarksAreMarkedInTheReportAndTiming) {
  const fs::path bench = driver_bench(dir_);
  const std::string readme = report(shared_ / "sweep", bench);
  EXPECT_NE(readme.find("| mujoco3:euler \u2020 |"), std::string::npos);
  EXPECT_EQ(readme.find("| mujoco:euler \u2020 |"), std::string::npos);
  EXPECT_NE(readme.find("\u2020 Measured by the engine's driver, in its own process"),
            std::string::npos);

  const auto t =
      cli(fmt::format("timing '{}' --csv '{}'", bench.string(), (dir_ / "timing.csv").string()));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("| mujoco3:euler \u2020 |"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("| mujoco:euler |"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("\u2020 measured by the engine's driver, in its own process"),
            std::string::npos)
      << t.out;
  const std::string csv = read_text(dir_ / "timing.csv");
  EXPECT_NE(csv.find(",driver_timed\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("mujoco3:euler,"), std::string::npos) << csv;

  // Without the counter, no mark anywhere.
  const auto plain = cli(fmt::format("timing '{}'", kBench.string()));
  EXPECT_EQ(plain.out.find("\u2020"), std::string::npos) << plain.out;
}

}  // namespace
