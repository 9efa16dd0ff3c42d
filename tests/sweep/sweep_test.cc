// Tests modalbench sweep and merge end to end, on small matrices: the summary
// lists every job; parallel equals serial; divergence, crashes and time-outs
// are recorded and the sweep goes on; an interrupted sweep resumes to the
// same results; shards merge into the unsharded sweep; bad input stops it
// before any job starts.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engines/registry.h"
#include "tests/support.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

using modalbench::testing::read_text;

// Two variants for the matrix: the first registered, and a semi-implicit
// Euler one (it diverges on `stiff` at dt 0.05: omega_2 dt = 2.4 > 2).
struct Variants {
  std::string first;
  std::string euler;
};
Variants pick_variants() {
  Variants v;
  for (const auto& ev : modalbench::all_variants()) {
    if (v.first.empty()) v.first = ev.full_name();
    if (v.euler.empty() && ev.variant->scheme == modalbench::Scheme::kSemiImplicitEuler &&
        ev.full_name() != v.first) {
      v.euler = ev.full_name();
    }
  }
  return v;
}

class SweepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    variants_ = pick_variants();
    if (variants_.first.empty() || variants_.euler.empty()) {
      GTEST_SKIP() << "needs two engine variants, one of them semi-implicit Euler";
    }
    dir_ = modalbench::testing::fresh_test_dir("modalbench-sweep-test");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string matrix() const {
    return fmt::format("--engines '{},{}' --scenarios paper,stiff --dt 1e-2,5e-3 --duration 0.5",
                       variants_.first, variants_.euler);
  }

  // Runs `modalbench <args>`; returns the exit code (stderr to a file).
  int run(const std::string& args, const std::string& env = "") {
    const std::string command = fmt::format("{} '{}' {} >/dev/null 2>'{}' </dev/null", env,
                                            MODALBENCH_CLI, args, (dir_ / "stderr").string());
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::string err() const { return read_text(dir_ / "stderr"); }

  static Json summary(const fs::path& out) { return Json::parse(read_text(out / "summary.json")); }

  // Each job's metrics without the wall-clock fields, which differ run to run.
  static std::map<std::string, Json> results(const fs::path& out) {
    std::map<std::string, Json> r;
    for (const Json& row : summary(out)) {
      const std::string folder = row["folder"];
      Json m = Json::parse(read_text(out / folder / "metrics.json"));
      m.erase("wall_seconds");
      m.erase("ns_per_step");
      r[folder] = {{"metrics", m},
                   {"trajectory", read_text(out / folder / "trajectory.csv")},
                   {"status", row["status"]}};
    }
    return r;
  }

  Variants variants_;
  fs::path dir_;
};

TEST_F(SweepTest, SummaryListsEveryJobAndTheManifestTracesIt) {
  const fs::path out = dir_ / "r";
  ASSERT_EQ(run(fmt::format("sweep {} --out '{}'", matrix(), out.string())), 0) << err();
  const Json s = summary(out);
  ASSERT_EQ(s.size(), 8u);  // 2 variants x 2 scenarios x 2 dt
  for (const Json& row : s) {
    EXPECT_EQ(row["status"], "ok") << row.dump();
    EXPECT_TRUE(fs::exists(out / row["folder"].get<std::string>() / "metrics.json"));
  }
  const Json m = Json::parse(read_text(out / "manifest.json"));
  for (const char* key : {"modalbench_version", "git_commit", "compiler", "cxx_flags", "cpu",
                          "date", "inputs", "engines"}) {
    EXPECT_TRUE(m.contains(key)) << key;
  }
  EXPECT_EQ(m["inputs"]["dt"], Json::array({1e-2, 5e-3}));
  const std::string csv = read_text(out / "summary.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9);
  EXPECT_EQ(csv.rfind("engine,variant,scenario,dt,status", 0), 0u);
  EXPECT_NE(read_text(out / "convergence.csv").find("observed_order"), std::string::npos);
}

TEST_F(SweepTest, ParallelJobsGiveTheSerialResultsBitForBit) {
  ASSERT_EQ(run(fmt::format("sweep {} --jobs 1 --out '{}'", matrix(), (dir_ / "a").string())), 0)
      << err();
  ASSERT_EQ(run(fmt::format("sweep {} --jobs 2 --out '{}'", matrix(), (dir_ / "b").string())), 0)
      << err();
  EXPECT_EQ(results(dir_ / "a"), results(dir_ / "b"));
}

TEST_F(SweepTest, DivergenceCrashAndTimeOutAreRecordedAndTheSweepGoesOn) {
  const fs::path out = dir_ / "r";
  const std::string config = (dir_ / "sweep.toml").string();
  std::ofstream(config) << fmt::format(
      "engines = [\"{}\", \"{}\"]\nscenarios = [\"stiff\"]\ndt = [0.05, 0.01]\nduration = 2.0\n"
      "timeout = 2\n",
      variants_.first, variants_.euler);
  // The first variant aborts (as a C library calling abort() would).
  ASSERT_EQ(run(fmt::format("sweep --config '{}' --out '{}'", config, out.string()),
                fmt::format("MODALBENCH_TEST_FAULT='{}=abort'", variants_.first)),
            0)
      << err();
  std::map<std::string, Json> by_folder;
  for (const Json& row : summary(out)) by_folder[row["folder"]] = row;
  ASSERT_EQ(by_folder.size(), 4u);
  for (const auto& [folder, row] : by_folder) {
    const std::string engine =
        fmt::format("{}:{}", row["engine"].get<std::string>(), row["variant"].get<std::string>());
    if (engine == variants_.first) {
      EXPECT_EQ(row["status"], "crashed") << row.dump();
      EXPECT_EQ(row["signal"], "Aborted") << row.dump();
    } else if (row["dt"] == 0.05) {
      EXPECT_EQ(row["status"], "diverged") << row.dump();
      EXPECT_GT(row["diverged_at"].get<double>(), 0.0);
    } else {
      EXPECT_EQ(row["status"], "ok") << row.dump();
    }
  }
  // A hang is stopped at the time limit.
  const fs::path hung = dir_ / "hung";
  ASSERT_EQ(run(fmt::format("sweep --config '{}' --out '{}'", config, hung.string()),
                fmt::format("MODALBENCH_TEST_FAULT='{}=hang'", variants_.first)),
            0)
      << err();
  for (const Json& row : summary(hung)) {
    if (fmt::format("{}:{}", row["engine"].get<std::string>(), row["variant"].get<std::string>()) ==
        variants_.first) {
      EXPECT_EQ(row["status"], "timed_out") << row.dump();
    }
  }
}

TEST_F(SweepTest, InterruptedSweepResumesToTheSameResults) {
  const fs::path whole = dir_ / "whole";
  ASSERT_EQ(run(fmt::format("sweep {} --jobs 1 --out '{}'", matrix(), whole.string())), 0) << err();

  // Start the same sweep, one job at a time, and interrupt it once a job is
  // done.
  const fs::path part = dir_ / "part";
  std::vector<std::string> args = {
      "modalbench",  "sweep",       "--engines", variants_.first + "," + variants_.euler,
      "--scenarios", "paper,stiff", "--dt",      "1e-2,5e-3",
      "--duration",  "0.5",         "--jobs",    "1",
      "--out",       part.string()};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  setenv("MODALBENCH_TEST_FAULT", (variants_.euler + "=hang").c_str(), 1);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, MODALBENCH_CLI, nullptr, nullptr, argv.data(), environ), 0);
  unsetenv("MODALBENCH_TEST_FAULT");
  // The hanging variant keeps the sweep busy until it is interrupted.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  auto done_jobs = [&] {
    int n = 0;
    if (!fs::exists(part)) return 0;
    for (const auto& e : fs::directory_iterator(part)) n += fs::exists(e.path() / "status.json");
    return n;
  };
  while (done_jobs() < 4 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // inside the hang
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  // Every finished job's files are whole; no temporary is left behind.
  for (const auto& e : fs::recursive_directory_iterator(part)) {
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
  for (const Json& row : summary(part)) {
    if (row["status"] == "not_run") continue;
    EXPECT_NO_THROW(
        Json::parse(read_text(part / row["folder"].get<std::string>() / "metrics.json")));
  }
  // Resumed without the fault, it ends where the uninterrupted sweep did.
  ASSERT_EQ(run(fmt::format("sweep {} --jobs 1 --resume --out '{}'", matrix(), part.string())), 0)
      << err();
  EXPECT_EQ(results(part), results(whole));
}

TEST_F(SweepTest, ShardsMergeIntoTheUnshardedSweep) {
  ASSERT_EQ(run(fmt::format("sweep {} --out '{}'", matrix(), (dir_ / "all").string())), 0) << err();
  for (int i = 1; i <= 3; ++i) {
    ASSERT_EQ(run(fmt::format("sweep {} --shard {}/3 --out '{}'", matrix(), i,
                              (dir_ / fmt::format("s{}", i)).string())),
              0)
        << err();
  }
  ASSERT_EQ(
      run(fmt::format("merge '{}' '{}' '{}' --out '{}'", (dir_ / "s1").string(),
                      (dir_ / "s2").string(), (dir_ / "s3").string(), (dir_ / "merged").string())),
      0)
      << err();
  EXPECT_EQ(results(dir_ / "merged"), results(dir_ / "all"));
}

// The first fixed-step variant of fourth order, if any.
std::string fourth_order_variant() {
  for (const auto& ev : modalbench::all_variants()) {
    if (ev.variant->order == 4 && ev.variant->accuracy == 0.0) return ev.full_name();
  }
  return "";
}

TEST_F(SweepTest, ConvergenceOrdersOfFirstAndFourthOrderVariants) {
  const std::string rk4 = fourth_order_variant();
  if (rk4.empty()) GTEST_SKIP() << "no fourth-order variant";
  const fs::path out = dir_ / "r";
  ASSERT_EQ(run(fmt::format("sweep --engines '{},{}' --scenarios paper --dt 4e-3,2e-3,1e-3 "
                            "--duration 2 --out '{}'",
                            variants_.euler, rk4, out.string())),
            0)
      << err();
  std::istringstream lines(read_text(out / "convergence.csv"));
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header,
            "engine,variant,scenario,nominal_order,step_control,observed_order,points,dt_max,"
            "dt_min");
  int rows = 0;
  for (std::string row; std::getline(lines, row); ++rows) {
    std::vector<std::string> f;
    std::stringstream cells(row);
    for (std::string c; std::getline(cells, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), 9u) << row;
    EXPECT_EQ(f[4], "fixed");
    EXPECT_EQ(f[6], "3") << row;  // every step above round-off here
    // Measured over this ladder: semi-implicit Euler 1.005, RK4 (MuJoCo)
    // 4.005 and RKM (Simbody) 4.01; 0.1 leaves room for any adapter of the
    // scheme, and none for a wrong order.
    EXPECT_NEAR(std::stod(f[5]), std::stod(f[3]), 0.1) << row;
  }
  EXPECT_EQ(rows, 2);
}

TEST_F(SweepTest, BadInputStopsBeforeAnyJob) {
  const fs::path out = dir_ / "r";
  EXPECT_EQ(run(fmt::format("sweep --engines 'nosuch:*' --out '{}'", out.string())), 2);
  EXPECT_NE(err().find("matches no engine variant"), std::string::npos) << err();
  EXPECT_EQ(run(fmt::format("sweep --engines '{}' --dt 1e-3,-1 --out '{}'", variants_.first,
                            out.string())),
            2);
  EXPECT_NE(err().find("must be a positive number"), std::string::npos) << err();
  EXPECT_EQ(run(fmt::format("sweep --engines '{}' --scenarios paper,, --out '{}'", variants_.first,
                            out.string())),
            2);
  EXPECT_EQ(run(fmt::format("sweep --engines '{}' --scenarios papr --out '{}'", variants_.first,
                            out.string())),
            2);
  EXPECT_NE(err().find("did you mean 'paper'"), std::string::npos) << err();
  EXPECT_FALSE(fs::exists(out));
  // A folder that holds a sweep: this one needs --resume, another is refused.
  ASSERT_EQ(run(fmt::format("sweep {} --out '{}'", matrix(), out.string())), 0) << err();
  EXPECT_EQ(run(fmt::format("sweep {} --out '{}'", matrix(), out.string())), 2);
  EXPECT_NE(err().find("--resume"), std::string::npos) << err();
  EXPECT_EQ(run(fmt::format("sweep --engines '{}' --scenarios paper --dt 1e-3 --out '{}'",
                            variants_.first, out.string())),
            2);
  EXPECT_NE(err().find("another sweep"), std::string::npos) << err();
  EXPECT_EQ(run(fmt::format("sweep {} --shard 4/3 --out '{}'", matrix(), (dir_ / "x").string())),
            2);
}

// A sweep file's [scenario_dt] gives a scenario time steps of its own; the
// manifest records them, --resume keeps them, and --dt replaces every list.
TEST_F(SweepTest, AScenariosOwnTimeStepsReplaceTheSweepsForItsJobs) {
  const fs::path file = dir_ / "own.toml";
  std::ofstream(file) << fmt::format(
      "engines = [\"{}\"]\nscenarios = [\"paper\", \"stiff\"]\ndt = [1e-2, 5e-3]\n"
      "duration = 0.2\n[scenario_dt]\nstiff = [2e-2]\n",
      variants_.first);
  const fs::path out = dir_ / "own";
  ASSERT_EQ(run(fmt::format("sweep --config '{}' --out '{}'", file.string(), out.string())), 0)
      << err();
  std::multiset<std::pair<std::string, double>> jobs;
  for (const Json& row : summary(out)) jobs.emplace(row["scenario"], row["dt"].get<double>());
  EXPECT_EQ(jobs, (std::multiset<std::pair<std::string, double>>{
                      {"paper", 1e-2}, {"paper", 5e-3}, {"stiff", 2e-2}}));
  const Json inputs = Json::parse(read_text(out / "manifest.json"))["inputs"];
  EXPECT_EQ(inputs["dt"], Json({1e-2, 5e-3}));
  EXPECT_EQ(inputs["scenario_dt"], Json({{"stiff", {2e-2}}}));
  // Resuming a finished sweep from its manifest runs nothing and keeps it.
  ASSERT_EQ(
      run(fmt::format("sweep --config '{}' --out '{}' --resume", file.string(), out.string())), 0)
      << err();
  EXPECT_EQ(summary(out).size(), 3u);
  // --dt is every scenario's.
  const fs::path all = dir_ / "all";
  ASSERT_EQ(
      run(fmt::format("sweep --config '{}' --dt 1e-2 --out '{}'", file.string(), all.string())), 0)
      << err();
  jobs.clear();
  for (const Json& row : summary(all)) jobs.emplace(row["scenario"], row["dt"].get<double>());
  EXPECT_EQ(jobs,
            (std::multiset<std::pair<std::string, double>>{{"paper", 1e-2}, {"stiff", 1e-2}}));
  EXPECT_EQ(Json::parse(read_text(all / "manifest.json"))["inputs"]["scenario_dt"], Json::object());
}

}  // namespace

namespace {

// The commit the sources are at, by git; empty outside a work tree.
std::string source_commit(const fs::path& dir) {
  const auto r = modalbench::testing::run_command(
      MODALBENCH_GIT, fmt::format("-C '{}' rev-parse HEAD", MODALBENCH_SOURCE_DIR), dir);
  return r.exit_code == 0 ? r.out.substr(0, r.out.find('\n')) : "";
}

TEST_F(SweepTest, ManifestNamesTheCommitThatWasBuilt) {
  const std::string head = source_commit(dir_);
  if (head.empty()) GTEST_SKIP() << "not a git work tree";
  const fs::path out = dir_ / "r";
  ASSERT_EQ(run(fmt::format("sweep --engines '{}' --scenarios paper --dt 1e-2 --duration 0.1 "
                            "--out '{}'",
                            variants_.first, out.string())),
            0)
      << err();
  const std::string commit =
      Json::parse(read_text(out / "manifest.json"))["git_commit"].get<std::string>();
  // Taken at build time: the commit built, marked when its tree had changes
  // (a build older than the last commit fails here: rebuild).
  EXPECT_TRUE(commit == head || commit == head + "-dirty") << commit << " vs HEAD " << head;
}

TEST_F(SweepTest, ProgressWithoutATerminalIsOneLinePerJob) {
  const fs::path out = dir_ / "r";
  ASSERT_EQ(run(fmt::format("sweep {} --jobs 2 --out '{}'", matrix(), out.string())), 0) << err();
  std::istringstream in(err());
  int job_lines = 0;
  for (std::string line; std::getline(in, line);) {
    EXPECT_EQ(line.find('\r'), std::string::npos) << line;  // nothing rewritten in place
    if (line.starts_with("sweep: [")) ++job_lines;
  }
  EXPECT_EQ(job_lines, 8) << err();
  EXPECT_NE(err().find("sweep: [8/8] "), std::string::npos) << err();
}

// A job is the run `modalbench run --out` makes, bit for bit, although the
// sweep builds its references once for every variant.
TEST_F(SweepTest, AJobIsWhatRunWrites) {
  const fs::path out = dir_ / "r";
  ASSERT_EQ(run(fmt::format("sweep {} --output-every 1 --out '{}'", matrix(), out.string())), 0)
      << err();
  const auto swept = results(out);
  for (const Json& row : summary(out)) {
    const std::string folder = row["folder"];
    const fs::path alone = dir_ / ("alone-" + folder);
    ASSERT_EQ(run(fmt::format("run --engine '{}:{}' --scenario {} --dt {:.17g} --duration 0.5 "
                              "--output-every 1 --trajectory-digits 10 --out '{}'",
                              row["engine"].get<std::string>(), row["variant"].get<std::string>(),
                              row["scenario"].get<std::string>(), row["dt"].get<double>(),
                              alone.string())),
              0)
        << err();
    Json m = Json::parse(read_text(alone / "metrics.json"));
    m.erase("wall_seconds");
    m.erase("ns_per_step");
    EXPECT_EQ(m, swept.at(folder)["metrics"]) << folder;
    EXPECT_EQ(read_text(alone / "trajectory.csv"),
              swept.at(folder)["trajectory"].get<std::string>())
        << folder;
  }
}

}  // namespace

namespace {

// An engine's own output while it builds a model (a warning) reaches the
// user once, as one line naming the engine, from `run`; in a sweep it goes
// whole to the job's log.txt and never to the sweep's own stderr.
TEST_F(SweepTest, EngineChatterGoesToTheJobsLogAndRunShowsItOnce) {
  // The variants that print while building the point-mass bob, as found.
  std::string chatty, said;
  for (const auto& ev : modalbench::all_variants()) {
    const auto r = modalbench::testing::run_command(
        MODALBENCH_CLI,
        fmt::format("run --engine '{}' --scenario paper-point-mass --duration 0.01",
                    ev.full_name()),
        dir_);
    const std::string marker = fmt::format("modalbench: {} printed while building the model: ",
                                           std::string(ev.engine->name));
    const auto at = r.err.find(marker);
    if (at == std::string::npos) continue;
    EXPECT_EQ(r.err.find('\n', at), r.err.size() - 1) << "more than one line: " << r.err;
    EXPECT_EQ(r.err.find("\x1b["), std::string::npos) << "terminal codes: " << r.err;
    chatty = ev.full_name();
    said = r.err.substr(at + marker.size());
    said = said.substr(0, said.find(" (and "));
    said = said.substr(0, said.find('\n'));
    break;
  }
  if (chatty.empty()) GTEST_SKIP() << "no registered variant prints while building a model";
  ASSERT_GT(said.size(), 20u) << said;
  const std::string tail = said.substr(said.size() - 20);
  const fs::path out = dir_ / "r";
  ASSERT_EQ(run(fmt::format("sweep --engines '{}' --scenarios paper-point-mass --dt 1e-2 "
                            "--duration 0.1 --out '{}'",
                            chatty, out.string())),
            0)
      << err();
  EXPECT_EQ(err().find(tail), std::string::npos) << err();
  const Json s = summary(out);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NE(read_text(out / s[0]["folder"].get<std::string>() / "log.txt").find(tail),
            std::string::npos);
}

}  // namespace
