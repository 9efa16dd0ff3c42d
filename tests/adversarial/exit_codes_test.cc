// The adversarial suite, exit codes as documented: `compare` judges only
// the jobs it matched (docs/compare.md) and exits 2, naming the file, when a
// job's metrics.json in either run is missing or damaged; modalbench-bench
// exits 2 with one line for a filter that matches nothing, a filter that is
// no regular expression, an unknown format and a repetition count below 1,
// and leaves no JSON (an earlier one untouched).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "tests/adversarial/adversarial.h"

namespace modalbench::adversarial {
namespace {

namespace fs = std::filesystem;
using modalbench::testing::expect_one_line_error;
using modalbench::testing::read_text;

// A scenario file named `name`, the paper's system with spring stiffness `k`.
std::string scenario_toml(const std::string& name, double k) {
  return fmt::format(
      "name = \"{}\"\n[parameters]\nm1 = 4.0\nm2 = 6.0\nk = {}\nL = 0.4\na = 0.2\ng = 9.81\n"
      "bob_radius = 0.01\n[initial]\ntheta0_deg = 5.0\nx0 = 0.02\nthetadot0 = 0.0\nxdot0 = 0.0\n"
      "[simulation]\nduration = 0.05\ndt = 1e-3\n",
      name, k);
}

class ExitCodesTest : public AdversarialTest {
 protected:
  // Two tiny sweeps of one scenario name: `a` (k = 100) and `b` (k = 200),
  // each at two steps (so that each has an observed order), made once.
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / fmt::format("modalbench-exit-codes-{}", ::getpid());
    fs::remove_all(root_);
    for (const auto& [run, k] : {std::pair{"a", 100.0}, std::pair{"b", 200.0}}) {
      const fs::path folder = root_ / fmt::format("{}-scenario", run);
      fs::create_directories(folder);
      std::ofstream(folder / "spring.toml") << scenario_toml("spring", k);
      const std::string command = fmt::format(
          "'{}' sweep --engines 'ode:step' --scenarios '{}' --dt 1e-2,5e-3,2.5e-3 --duration 0.05 "
          "--jobs 1 --out '{}' >/dev/null 2>>'{}' </dev/null",
          MODALBENCH_CLI, (folder / "spring.toml").string(), (root_ / run).string(),
          (root_ / "sweep.log").string());
      sweeps_ok_ = std::system(command.c_str()) == 0 && sweeps_ok_;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  void SetUp() override {
    AdversarialTest::SetUp();
    ASSERT_TRUE(sweeps_ok_) << read_text(root_ / "sweep.log");
    for (const char* run : {"a", "b"}) {
      fs::copy(root_ / run, dir_ / run, fs::copy_options::recursive);
    }
  }

  // The metrics.json of the first job folder of results folder `run`.
  fs::path first_metrics(const std::string& run) const {
    for (const auto& entry : fs::recursive_directory_iterator(dir_ / run)) {
      if (entry.path().filename() == "metrics.json") return entry.path();
    }
    ADD_FAILURE() << "no metrics.json in " << run;
    return {};
  }

  static inline fs::path root_;
  static inline bool sweeps_ok_ = true;
};

// Jobs whose parameters differ are listed as in one run only and never
// judged: not their metrics, not an observed order fitted on them.
TEST_F(ExitCodesTest, CompareJudgesOnlyTheJobsItMatched) {
  const auto before = snapshot(dir_);
  // Either way round: one of them has the lower observed order.
  for (const auto& [first, second] : {std::pair{"a", "b"}, std::pair{"b", "a"}}) {
    SCOPED_TRACE(fmt::format("{} against {}", first, second));
    const fs::path out = dir_ / fmt::format("{}-vs-{}", first, second);
    const Result r = run(fmt::format("compare '{}' '{}' --out '{}'", (dir_ / first).string(),
                                     (dir_ / second).string(), out.string()));
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("jobs in one run only"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("its parameters differ from the other run's: k"), std::string::npos)
        << r.out;
    const std::string json = read_text(out / "compare.json");
    EXPECT_NE(json.find("\"matched_jobs\": 0"), std::string::npos) << json;
    EXPECT_NE(json.find("\"worse\": false"), std::string::npos) << json;
    EXPECT_NE(json.find("observed order not compared"), std::string::npos) << json;
  }
  expect_all_still_there(before, dir_);
}

// A job the summary says is ok whose metrics.json is deleted or cut in half,
// in the before or the after run: exit 2 with one line naming the file,
// never a comparison that quietly leaves the job out (and no --out folder).
TEST_F(ExitCodesTest, CompareOfARunWithAMetricsFileMissingOrDamagedExitsTwoNamingIt) {
  fs::copy(dir_ / "b", dir_ / "whole", fs::copy_options::recursive);
  const fs::path metrics = first_metrics("b");
  const std::string name = fs::relative(metrics, dir_).string();
  const std::string text = read_text(metrics);
  for (const bool deleted : {true, false}) {
    SCOPED_TRACE(deleted ? "deleted" : "cut in half");
    if (deleted) {
      fs::remove(metrics);
    } else {
      std::ofstream(metrics, std::ios::trunc) << text.substr(0, text.size() / 2);
    }
    for (const char* captured : {"stdout", "stderr"}) fs::remove(dir_ / captured);  // the runs'
    const auto before = snapshot(dir_);
    for (const auto& [first, second] : {std::pair{"whole", "b"}, std::pair{"b", "whole"}}) {
      const Result r = run(fmt::format("compare '{}' '{}' --out '{}'", (dir_ / first).string(),
                                       (dir_ / second).string(), (dir_ / "out").string()));
      SCOPED_TRACE(fmt::format("{} against {}", first, second));
      expect_one_line_error(r, name);
      EXPECT_FALSE(fs::exists(dir_ / "out"));
    }
    expect_all_still_there(before, dir_);
  }
}

#ifdef MODALBENCH_BENCH

// modalbench-bench's bad runs: exit 2, one line, no JSON written, an
// earlier JSON of the same name untouched.
TEST_F(ExitCodesTest, BenchBadFlagsExitTwoWithOneLineAndNoJson) {
  std::ofstream(dir_ / "earlier.json") << "{\"an earlier run\": true}\n";
  const auto before = snapshot(dir_);
  const struct {
    const char* flag;
    const char* fragment;
  } cases[] = {
      {"--benchmark_filter=no-such-benchmark", "matches no benchmark"},
      {"'--benchmark_filter=step/(unclosed'", "not a regular expression"},
      {"--benchmark_format=bogus", "--benchmark_format: 'bogus' is not a format"},
      {"--benchmark_repetitions=-1", "--benchmark_repetitions: '-1'"},
      {"--benchmark_repetitions=0", "--benchmark_repetitions: '0'"},
  };
  for (const auto& c : cases) {
    for (const char* out : {"new.json", "earlier.json"}) {
      const Result r = modalbench::testing::run_command(
          MODALBENCH_BENCH,
          fmt::format("{} --benchmark_min_time=0.001 '--benchmark_out={}'", c.flag,
                      (dir_ / out).string()),
          dir_);
      SCOPED_TRACE(fmt::format("{} into {}", c.flag, out));
      expect_one_line_error(r, c.fragment);
      EXPECT_FALSE(fs::exists(dir_ / "new.json"));
    }
    // Without --benchmark_out, the same exit and line.
    expect_one_line_error(modalbench::testing::run_command(MODALBENCH_BENCH, c.flag, dir_),
                          c.fragment);
  }
  expect_all_still_there(before, dir_);
  for (const auto& entry : fs::directory_iterator(dir_)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(before.count(name) > 0 || name == "stdout" || name == "stderr") << name;
  }
}

#endif

}  // namespace
}  // namespace modalbench::adversarial
