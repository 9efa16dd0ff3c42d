// The adversarial suite, children of killed commands: `report` killed with
// SIGKILL or SIGTERM while gnuplot draws leaves no gnuplot running (and, on
// SIGTERM, no folder half-built), and a gnuplot that never returns ends the
// report at its time-out with a one-line error. gnuplot is a script that
// records its pid and sleeps; the test process is a child subreaper, so that
// a gnuplot the report left behind becomes its child and is found.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "tests/adversarial/adversarial.h"

namespace modalbench::adversarial {
namespace {

namespace fs = std::filesystem;
using modalbench::testing::read_text;

class ChildrenTest : public AdversarialTest {
 protected:
  // One tiny sweep for every test (only read), made once per test process.
  static void SetUpTestSuite() {
    ::prctl(PR_SET_CHILD_SUBREAPER, 1);
    sweep_root_ = fs::temp_directory_path() / fmt::format("modalbench-children-{}", ::getpid());
    fs::remove_all(sweep_root_);
    fs::create_directories(sweep_root_);
    const std::string command = fmt::format(
        "'{}' sweep --engines ode:step --scenarios paper --dt 1e-2,5e-3 --duration 0.05 --jobs 1 "
        "--out '{}' >/dev/null 2>'{}' </dev/null",
        MODALBENCH_CLI, (sweep_root_ / "results").string(), (sweep_root_ / "sweep.log").string());
    sweep_ok_ = std::system(command.c_str()) == 0;
  }
  static void TearDownTestSuite() { fs::remove_all(sweep_root_); }

  void SetUp() override {
    AdversarialTest::SetUp();
    ASSERT_TRUE(sweep_ok_) << read_text(sweep_root_ / "sweep.log");
    fs::copy(sweep_root_ / "results", dir_ / "results", fs::copy_options::recursive);
    // A gnuplot that records its pid and never returns (exec keeps the pid).
    gnuplot_ = dir_ / "slow-gnuplot";
    std::ofstream(gnuplot_) << fmt::format("#!/bin/sh\necho $$ >> '{}'\nexec sleep 60\n",
                                           pids_file().string());
    fs::permissions(gnuplot_, fs::perms::owner_all);
    before_ = snapshot(dir_);
  }

  void TearDown() override {
    // Whatever the report left (a failing test) is killed, not left running.
    for (const pid_t pid : gnuplot_pids()) ::kill(pid, SIGKILL);
    while (::waitpid(-1, nullptr, WNOHANG) > 0) {
    }
    AdversarialTest::TearDown();
  }

  fs::path pids_file() const { return dir_ / "gnuplot.pids"; }

  std::vector<pid_t> gnuplot_pids() const {
    std::vector<pid_t> pids;
    std::istringstream in(read_text(pids_file()));
    for (long pid = 0; in >> pid;) pids.push_back(static_cast<pid_t>(pid));
    return pids;
  }

  // Starts `modalbench report` on the copy of the sweep with the slow gnuplot.
  pid_t start_report() const {
    const std::string out = (dir_ / "stdout").string(), err = (dir_ / "stderr").string();
    const std::string results = (dir_ / "results").string(), report = (dir_ / "report").string();
    const std::string gnuplot = gnuplot_.string();
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::dup2(::open("/dev/null", O_RDONLY), STDIN_FILENO);
      ::dup2(::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), STDOUT_FILENO);
      ::dup2(::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), STDERR_FILENO);
      ::execl(MODALBENCH_CLI, MODALBENCH_CLI, "report", results.c_str(), "--out", report.c_str(),
              "--gnuplot", gnuplot.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  }

  // Waits (at most `seconds`) until gnuplot has started.
  bool wait_for_gnuplot(double seconds) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (!gnuplot_pids().empty()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  // True when `pid` has ended within `seconds`: reaped here (the report
  // died first and its orphan came to this subreaper), or gone already.
  static bool ended(pid_t pid, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      const pid_t r = ::waitpid(pid, nullptr, WNOHANG);
      if (r == pid || (r < 0 && ::kill(pid, 0) != 0)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  // Every folder in dir_ the report may have staged into.
  std::vector<std::string> staging_left() const {
    std::vector<std::string> left;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      if (name.starts_with(".report.")) left.push_back(name);
    }
    return left;
  }

  static inline fs::path sweep_root_;
  static inline bool sweep_ok_ = false;
  fs::path gnuplot_;
  std::map<std::string, std::string> before_;
};

// SIGKILL gives the report no chance to clean up: its gnuplot dies with it
// (the death signal), and the user's files are as they were.
TEST_F(ChildrenTest, ReportKilledBySigkillLeavesNoGnuplotRunning) {
  const pid_t report = start_report();
  ASSERT_TRUE(wait_for_gnuplot(60)) << read_text(dir_ / "stderr");
  ASSERT_EQ(::kill(report, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(report, &status, 0), report);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  const std::vector<pid_t> pids = gnuplot_pids();
  ASSERT_FALSE(pids.empty());
  for (const pid_t pid : pids) EXPECT_TRUE(ended(pid, 10)) << "gnuplot " << pid << " still runs";
  EXPECT_FALSE(fs::exists(dir_ / "report"));
  expect_all_still_there(before_, dir_);
}

// SIGTERM: the report kills its gnuplot runs, removes the folder it was
// building, and exits 128 + 15 with one line saying why.
TEST_F(ChildrenTest, ReportGivenSigtermKillsGnuplotAndRemovesItsStaging) {
  const pid_t report = start_report();
  ASSERT_TRUE(wait_for_gnuplot(60)) << read_text(dir_ / "stderr");
  ASSERT_FALSE(staging_left().empty());  // the test sees the folder being built
  ASSERT_EQ(::kill(report, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(report, &status, 0), report);
  ASSERT_TRUE(WIFEXITED(status)) << "report did not exit by itself";
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  const std::string err = read_text(dir_ / "stderr");
  EXPECT_EQ(err.find('\n'), err.size() - 1) << err;
  EXPECT_NE(err.find("interrupted by SIGTERM"), std::string::npos) << err;
  const std::vector<pid_t> pids = gnuplot_pids();
  ASSERT_FALSE(pids.empty());
  for (const pid_t pid : pids) EXPECT_TRUE(ended(pid, 10)) << "gnuplot " << pid << " still runs";
  EXPECT_TRUE(staging_left().empty()) << staging_left().front();
  EXPECT_FALSE(fs::exists(dir_ / "report"));
  expect_all_still_there(before_, dir_);
}

// A gnuplot that never returns is killed at the time-out: the report ends
// with one line naming the script and the limit, its gnuplot runs are gone
// and nothing is half-built.
TEST_F(ChildrenTest, GnuplotThatNeverReturnsEndsTheReportAtTheTimeout) {
  const auto start = std::chrono::steady_clock::now();
  const Result r =
      run(fmt::format("report '{}' --out '{}' --gnuplot '{}' --gnuplot-timeout 1",
                      (dir_ / "results").string(), (dir_ / "report").string(), gnuplot_.string()));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 50.0);  // far below the script's 60 s sleep
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find("did not finish"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("within 1 s"), std::string::npos) << r.err;
  const std::vector<pid_t> pids = gnuplot_pids();
  ASSERT_FALSE(pids.empty());
  for (const pid_t pid : pids) EXPECT_TRUE(ended(pid, 10)) << "gnuplot " << pid << " still runs";
  EXPECT_TRUE(staging_left().empty());
  EXPECT_FALSE(fs::exists(dir_ / "report"));
  expect_all_still_there(before_, dir_);
}

// A time-out that is not a number of seconds >= 0 is refused before any work.
TEST_F(ChildrenTest, ABadGnuplotTimeoutIsRefused) {
  for (const char* bad : {"-1", "soon", "nan", "1e999"}) {
    const Result r = run(fmt::format("report '{}' --out '{}' --gnuplot '{}' --gnuplot-timeout {}",
                                     (dir_ / "results").string(), (dir_ / "report").string(),
                                     gnuplot_.string(), bad));
    modalbench::testing::expect_one_line_error(r, "--gnuplot-timeout");
  }
  EXPECT_TRUE(gnuplot_pids().empty());
  EXPECT_FALSE(fs::exists(dir_ / "report"));
  expect_all_still_there(before_, dir_);
}

}  // namespace
}  // namespace modalbench::adversarial
