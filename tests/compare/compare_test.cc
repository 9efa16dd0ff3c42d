// Tests modalbench compare end to end on tiny sweeps of ODE's two variants
// (`paper`, two time steps, 0.5 s): a run against itself and against a
// second run of the same sweep (no change, exit 0); against the same sweep
// with QuickStep's iterations changed through the sweep's engine option (the
// errors change, exit 1 the way they got worse); against a sweep of another
// matrix (jobs in one run only); against a sweep whose QuickStep jobs crash
// (status changes); bad input; and the report's "What changed" section.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engines/registry.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using modalbench::testing::read_text;
using modalbench::testing::run_command;

const fs::path kBench = fs::path(MODALBENCH_SOURCE_DIR) / "tests/report/data/report_bench.json";

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

bool has_ode() {
  for (const auto& ev : modalbench::all_variants()) {
    if (ev.full_name() == "ode:quickstep") return true;
  }
  return false;
}

// The sweeps every test reads: made once per build of modalbench under a
// lock (ctest runs each test in a process of its own), like the report's.
class CompareTest : public ::testing::Test {
 protected:
  static constexpr const char* kMatrix =
      "--engines 'ode:*' --scenarios paper --duration 0.5 --jobs 2";

  static void SetUpTestSuite() {
    if (!has_ode()) return;
    root_ = fs::path(MODALBENCH_TEST_ARTIFACTS) / "compare-test-sweeps";
    ok_ = modalbench::testing::shared_artifacts(
        root_, MODALBENCH_CLI, "a/summary.json", [](const fs::path& shared) {
          auto sweep = [&](const std::string& name, const std::string& args,
                           const std::string& env = "") {
            const std::string command = fmt::format(
                "{} '{}' sweep {} {} --out '{}' >/dev/null 2>'{}' </dev/null", env, MODALBENCH_CLI,
                kMatrix, args, (shared / name).string(), (shared / (name + ".log")).string());
            return std::system(command.c_str()) == 0;
          };
          return sweep("a", "--dt 1e-2,5e-3") && sweep("a2", "--dt 1e-2,5e-3") &&
                 sweep("b", "--dt 1e-2,5e-3 --engine-opt ode:quickstep:iterations=100") &&
                 sweep("c", "--dt 1e-2,2e-3") &&
                 sweep("d", "--dt 1e-2,5e-3", "MODALBENCH_TEST_FAULT=ode:quickstep=segv");
        });
  }

  void SetUp() override {
    if (!has_ode()) GTEST_SKIP() << "needs ODE";
    ASSERT_TRUE(ok_) << "the fixture sweeps failed: see " << root_.string() << "/*.log";
    dir_ = modalbench::testing::fresh_test_dir("modalbench-compare-test");
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  static fs::path run_dir(const std::string& name) { return root_ / name; }

  modalbench::testing::CommandResult compare(const std::string& before, const std::string& after,
                                             const std::string& extra = "") const {
    return run_command(MODALBENCH_CLI,
                       fmt::format("compare '{}' '{}' {}", run_dir(before).string(),
                                   run_dir(after).string(), extra),
                       dir_);
  }

  // compare.json of a comparison written to a fresh folder (its exit code
  // checked unless kAnyExit).
  static constexpr int kAnyExit = -100;
  Json compare_json(const std::string& before, const std::string& after, int expected_exit) {
    const fs::path out = dir_ / fmt::format("cmp-{}-{}", before, after);
    const auto r = compare(before, after, fmt::format("--out '{}'", out.string()));
    if (expected_exit != kAnyExit) {
      EXPECT_EQ(r.exit_code, expected_exit) << r.out << r.err;
    }
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
    EXPECT_TRUE(fs::exists(out / "compare.md")) << r.err;
    return Json::parse(read_text(out / "compare.json"));
  }

  static Json metric(const Json& c, const std::string& variant, double dt,
                     const std::string& name) {
    for (const Json& m : c["metrics"]) {
      if (m["engine"].get<std::string>() + ":" + m["variant"].get<std::string>() == variant &&
          m["metric"] == name && (m["dt"].is_null() ? std::isnan(dt) : m["dt"] == dt)) {
        return m;
      }
    }
    return nullptr;
  }

  static inline fs::path root_;
  static inline bool ok_ = false;
  fs::path dir_;
};

TEST_F(CompareTest, ARunAgainstItselfAndAgainstARerunHasNoChange) {
  for (const char* other : {"a", "a2"}) {
    const Json c = compare_json("a", other, 0);
    EXPECT_FALSE(c["worse"].get<bool>());
    EXPECT_EQ(c["counts"]["matched_jobs"], 4);
    EXPECT_TRUE(c["only"].empty());
    EXPECT_TRUE(c["status_changes"].empty());
    EXPECT_TRUE(c["settings"].empty()) << c["settings"].dump();
    ASSERT_GT(c["metrics"].size(), 4u * 16u);  // every metric of every job, and the orders
    for (const Json& m : c["metrics"]) {
      EXPECT_EQ(m["verdict"], "same") << m.dump();
      EXPECT_EQ(m["change"], 0.0) << m.dump();  // the sweep is deterministic, bit for bit
    }
    for (const Json& v : c["versions"]) {
      if (v["what"] != "date") {
        EXPECT_FALSE(v["differs"].get<bool>()) << v.dump();
      }
    }
  }
  const auto r = compare("a", "a");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("accuracy: no metric changed."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no accuracy metric or status got worse"), std::string::npos) << r.out;
}

TEST_F(CompareTest, FewerQuickStepIterationsMakeTheErrorsWorseAndExitOne) {
  // b gave QuickStep 100 iterations with the sweep's engine option; a has
  // ODE's default 20. The manifests and metrics record it.
  const Json manifest = Json::parse(read_text(run_dir("b") / "manifest.json"));
  EXPECT_EQ(manifest["inputs"]["engine_options"]["by_variant"]["ode:quickstep"]["iterations"],
            "100");
  EXPECT_FALSE(manifest["inputs"]["engine_options"]["by_variant"].contains("ode:step"));
  const Json metrics =
      Json::parse(read_text(run_dir("b") / "ode-quickstep__paper__dt0.01" / "metrics.json"));
  EXPECT_EQ(metrics["engine_options"]["iterations"], "100");
  EXPECT_EQ(metrics["engine_info"]["iterations"], "100");

  // From 100 back to 20 iterations: QuickStep's joints are solved less well,
  // and its error against the nonlinear reference grows at every dt.
  const Json c = compare_json("b", "a", 1);
  EXPECT_TRUE(c["worse"].get<bool>());
  for (double dt : {1e-2, 5e-3}) {
    const Json q = metric(c, "ode:quickstep", dt, "errors.vs_nonlinear.rms.theta");
    ASSERT_TRUE(q.is_object()) << dt;
    EXPECT_EQ(q["verdict"], "worse") << q.dump();
    EXPECT_GT(q["after"].get<double>(), q["before"].get<double>());
    EXPECT_NEAR(q["relative_change"].get<double>(),
                (q["after"].get<double>() - q["before"].get<double>()) / q["before"].get<double>(),
                1e-12);
    // dWorldStep has no such option: its jobs are the same bit for bit.
    const Json s = metric(c, "ode:step", dt, "errors.vs_nonlinear.rms.theta");
    ASSERT_TRUE(s.is_object());
    EXPECT_EQ(s["verdict"], "same");
    EXPECT_EQ(s["change"], 0.0);
  }
  // The settings that differ, side by side.
  bool options = false, info = false;
  for (const Json& s : c["settings"]) {
    if (s["what"] == "ode:quickstep engine options") {
      options = true;
      EXPECT_EQ(s["before"], "iterations=100");
      EXPECT_EQ(s["after"], "none");
    }
    if (s["what"] == "ode:quickstep engine_info.iterations") {
      info = true;
      EXPECT_EQ(s["before"], "100");
      EXPECT_EQ(s["after"], "20");
    }
    EXPECT_EQ(s["what"].get<std::string>().rfind("ode:step", 0), std::string::npos) << s.dump();
  }
  EXPECT_TRUE(options && info) << c["settings"].dump();
  // Largest change first, in decades (|log10(after / before)|), so that an
  // error divided by 10 ranks with one multiplied by 10.
  const auto r = compare("b", "a", "--limit 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("WORSE:"), std::string::npos) << r.out;
  double last = INFINITY;
  for (const Json& m : c["metrics"]) {
    const double size = m["decades"].is_number() ? m["decades"].get<double>() : INFINITY;
    if (m["before"].is_number() && m["after"].is_number() && m["before"] != 0.0 &&
        m["after"] != 0.0) {
      EXPECT_NEAR(size,
                  std::abs(std::log10(std::abs(m["after"].get<double>()) /
                                      std::abs(m["before"].get<double>()))),
                  1e-12)
          << m.dump();
    }
    EXPECT_LE(size, last) << m.dump();
    last = size;
  }
  // The other way, QuickStep's theta error falls: better.
  const Json back = compare_json("a", "b", kAnyExit);
  EXPECT_EQ(metric(back, "ode:quickstep", 1e-2, "errors.vs_nonlinear.rms.theta")["verdict"],
            "better");
  // A tolerance wider than every change: nothing is worse.
  double largest = 0.0;
  for (const Json& m : c["metrics"]) {
    if (m["relative_change"].is_number()) {
      largest = std::max(largest, std::abs(m["relative_change"].get<double>()));
    }
  }
  EXPECT_EQ(compare("b", "a", fmt::format("--tolerance {}", 2.0 * largest)).exit_code, 0);
}

TEST_F(CompareTest, RunsOfDifferentMatricesListTheJobsInOneOnly) {
  // a: dt 1e-2 and 5e-3; c: dt 1e-2 and 2e-3. The dt 1e-2 jobs match.
  const Json c = compare_json("a", "c", 0);
  EXPECT_EQ(c["counts"]["matched_jobs"], 2);
  EXPECT_EQ(c["counts"]["only_before"], 2);
  EXPECT_EQ(c["counts"]["only_after"], 2);
  for (const Json& o : c["only"]) {
    EXPECT_EQ(o["dt"], o["run"] == "before" ? 5e-3 : 2e-3) << o.dump();
    EXPECT_EQ(o["status"], "ok");
  }
  for (const Json& m : c["metrics"]) {
    EXPECT_TRUE(m["dt"].is_number()) << m.dump();
    EXPECT_EQ(m["dt"], 1e-2);
    EXPECT_EQ(m["change"], 0.0) << m.dump();
  }
  // The observed orders are fitted over other steps (5e-3 against 2e-3):
  // another measurement, named and not compared.
  ASSERT_EQ(c["notes"].size(), 2u) << c["notes"].dump();
  EXPECT_NE(c["notes"][0].get<std::string>().find("observed order not compared"),
            std::string::npos);
  const auto r = compare("a", "c");
  EXPECT_NE(r.out.find("jobs in one run only"), std::string::npos) << r.out;
}

TEST_F(CompareTest, AStatusChangeIsWorseFromOkAndBetterToOk) {
  // d: every QuickStep job crashed (a fault injected for the tests).
  const Json c = compare_json("a", "d", 1);
  ASSERT_EQ(c["status_changes"].size(), 2u) << c["status_changes"].dump();
  for (const Json& s : c["status_changes"]) {
    EXPECT_EQ(s["variant"], "quickstep");
    EXPECT_EQ(s["before"], "ok");
    EXPECT_EQ(s["after"], "crashed");
    EXPECT_EQ(s["verdict"], "worse");
  }
  const Json back = compare_json("d", "a", 0);
  for (const Json& s : back["status_changes"]) EXPECT_EQ(s["verdict"], "better");
  EXPECT_FALSE(back["worse"].get<bool>());
}

TEST_F(CompareTest, BadInputIsNamedWithExitTwo) {
  auto expect_error = [](const modalbench::testing::CommandResult& r, const std::string& text) {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  const std::string a = run_dir("a").string();
  const fs::path missing = dir_ / "missing";
  expect_error(
      run_command(MODALBENCH_CLI, fmt::format("compare '{}' '{}'", missing.string(), a), dir_),
      fmt::format("BEFORE_DIR {}: does not exist", missing.string()));
  const fs::path empty = dir_ / "empty";
  fs::create_directories(empty);
  expect_error(
      run_command(MODALBENCH_CLI, fmt::format("compare '{}' '{}'", a, empty.string()), dir_),
      fmt::format("AFTER_DIR {}: is not a results folder", empty.string()));
  write_text(dir_ / "file", "x");
  expect_error(run_command(MODALBENCH_CLI,
                           fmt::format("compare '{}' '{}'", a, (dir_ / "file").string()), dir_),
               "is not a folder");
  // A damaged manifest is named, never trusted.
  const fs::path damaged = dir_ / "damaged";
  fs::copy(run_dir("a"), damaged, fs::copy_options::recursive);
  write_text(damaged / "manifest.json", "{\"inputs\": 3");
  expect_error(
      run_command(MODALBENCH_CLI, fmt::format("compare '{}' '{}'", a, damaged.string()), dir_),
      (damaged / "manifest.json").string());
  expect_error(compare("a", "a", "--tolerance -1"), "--tolerance -1: must be");
  expect_error(compare("a", "a", "--tolerance abc"), "--tolerance abc: must be");
  expect_error(compare("a", "a", fmt::format("--bench-before '{}'", kBench.string())),
               "give both --bench-before and --bench-after");
  write_text(dir_ / "bad.json", "not json");
  expect_error(compare("a", "a",
                       fmt::format("--bench-before '{}' --bench-after '{}'",
                                   (dir_ / "bad.json").string(), kBench.string())),
               (dir_ / "bad.json").string());
  // --out holding something else is refused before the work.
  const fs::path other = dir_ / "other";
  fs::create_directories(other);
  write_text(other / "keep.txt", "mine");
  expect_error(compare("a", "a", fmt::format("--out '{}'", other.string())), "holds keep.txt");
  EXPECT_EQ(read_text(other / "keep.txt"), "mine");
}

TEST_F(CompareTest, TheTimeIsComparedThroughTheBenchmarksMediansAndNeverGates) {
  const fs::path out = dir_ / "timed";
  const auto r = compare("a", "a",
                         fmt::format("--bench-before '{}' --bench-after '{}' --out '{}'",
                                     kBench.string(), kBench.string(), out.string()));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const Json c = Json::parse(read_text(out / "compare.json"));
  ASSERT_FALSE(c["timing"].empty());
  for (const Json& t : c["timing"]) {
    if (t["error"] == "") {
      EXPECT_EQ(t["change_ns"], 0.0) << t.dump();
    }
  }
  // The bench's context is shown side by side.
  bool commit = false;
  for (const Json& v : c["versions"]) commit = commit || v["what"] == "benchmark modalbench_commit";
  EXPECT_TRUE(commit) << c["versions"].dump();
  // An earlier comparison's folder is replaced whole.
  const auto again = compare("b", "a", fmt::format("--out '{}'", out.string()));
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_TRUE(Json::parse(read_text(out / "compare.json"))["timing"].empty());
}

TEST_F(CompareTest, TheReportSaysWhatChangedAgainstItsBaseline) {
  const fs::path report = dir_ / "report";
  const auto r =
      run_command(MODALBENCH_CLI,
                  fmt::format("report '{}' --baseline '{}' --out '{}'", run_dir("a").string(),
                              run_dir("b").string(), report.string()),
                  dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string md = read_text(report / "README.md");
  const auto at = md.find("## What changed");
  ASSERT_NE(at, std::string::npos);
  const std::string section = md.substr(at, md.find("\n## ", at + 1) - at);
  // The same comparison as modalbench compare b a.
  const Json c = compare_json("b", "a", 1);
  EXPECT_NE(section.find(fmt::format("{} jobs in both", c["counts"]["matched_jobs"].get<int>())),
            std::string::npos)
      << section;
  EXPECT_NE(section.find(fmt::format("{} got worse", c["counts"]["worse"].get<int>())),
            std::string::npos)
      << section;
  EXPECT_NE(section.find("would exit 1"), std::string::npos) << section;
  EXPECT_NE(section.find("ode:quickstep engine\\_info.iterations"), std::string::npos) << section;
  // The largest change is the table's first row (Markdown escapes '_').
  std::string largest = c["metrics"][0]["metric"].get<std::string>();
  for (std::size_t i = largest.find('_'); i != std::string::npos; i = largest.find('_', i + 2)) {
    largest.replace(i, 1, "\\_");
  }
  const auto table = section.find("| job | metric |");
  ASSERT_NE(table, std::string::npos) << section;
  const auto first_row = section.find('\n', section.find('\n', table) + 1) + 1;
  EXPECT_NE(section.substr(first_row, section.find('\n', first_row) - first_row).find(largest),
            std::string::npos)
      << section;
  EXPECT_NE(read_text(report / "index.html").find("What changed"), std::string::npos);
  // With both benchmarks, the time per step too (the same file twice: no change).
  const fs::path timed = dir_ / "timed-report";
  const auto t = run_command(
      MODALBENCH_CLI,
      fmt::format("report '{}' --bench '{}' --baseline '{}' --baseline-bench '{}' --out '{}'",
                  run_dir("a").string(), kBench.string(), run_dir("b").string(), kBench.string(),
                  timed.string()),
      dir_);
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const std::string timed_md = read_text(timed / "README.md");
  const auto timed_at = timed_md.find("## What changed");
  ASSERT_NE(timed_at, std::string::npos);
  EXPECT_NE(timed_md.find("Time per step, the median", timed_at), std::string::npos);
  const auto lonely =
      run_command(MODALBENCH_CLI,
                  fmt::format("report '{}' --baseline-bench '{}' --out '{}'", run_dir("a").string(),
                              kBench.string(), (dir_ / "report3").string()),
                  dir_);
  EXPECT_EQ(lonely.exit_code, 2);
  EXPECT_NE(lonely.err.find("give the baseline run with --baseline"), std::string::npos)
      << lonely.err;
  // A baseline that is not a results folder stops the report with its name.
  const auto bad =
      run_command(MODALBENCH_CLI,
                  fmt::format("report '{}' --baseline '{}' --out '{}'", run_dir("a").string(),
                              (dir_ / "nowhere").string(), (dir_ / "report2").string()),
                  dir_);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("nowhere: does not exist"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "report2"));
}

}  // namespace
