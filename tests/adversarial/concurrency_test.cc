// Concurrent writers of one results folder (issue 28, class 3): one sweep
// per folder, a killed sweep leaves no stale lock, and merge and score
// --out into a folder being written are refused naming the pid.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "tests/adversarial/adversarial.h"

extern char** environ;

namespace modalbench::adversarial {
namespace {

namespace fs = std::filesystem;
using modalbench::testing::expect_one_line_error;
using modalbench::testing::read_text;
using Json = nlohmann::json;

void write_file(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// Waits (a generous bound) until `path` exists.
bool wait_for(const fs::path& path) {
  for (int i = 0; i < 400; ++i) {
    if (fs::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

class ConcurrencyTest : public AdversarialTest {
 protected:
  // A sweep left hanging by a failed assertion is killed, not waited for.
  void TearDown() override {
    if (sweep_ > 0) kill_sweep(sweep_);
    AdversarialTest::TearDown();
  }

  // Starts `modalbench args...` in dir_ with mujoco:rk4's job hanging, its
  // output in dir_/bg.err; returns its pid.
  pid_t start_hanging_sweep(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {MODALBENCH_CLI};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c_argv;
    for (std::string& a : argv) c_argv.push_back(a.data());
    c_argv.push_back(nullptr);
    std::vector<std::string> env = {"MODALBENCH_TEST_FAULT=mujoco:rk4=hang"};
    for (char** e = environ; *e != nullptr; ++e) env.emplace_back(*e);
    std::vector<char*> c_env;
    for (std::string& e : env) c_env.push_back(e.data());
    c_env.push_back(nullptr);
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    const std::string err = (dir_ / "bg.err").string();
    posix_spawn_file_actions_addopen(&files, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&files, 0, "/dev/null", O_RDONLY, 0);
    pid_t pid = -1;
    const std::string cwd = dir_.string();
    const std::string old = fs::current_path().string();
    fs::current_path(cwd);
    const int rc = posix_spawn(&pid, MODALBENCH_CLI, &files, nullptr, c_argv.data(), c_env.data());
    fs::current_path(old);
    posix_spawn_file_actions_destroy(&files);
    EXPECT_EQ(rc, 0);
    sweep_ = pid;
    return pid;
  }

  // Kills the sweep started above with SIGKILL and reaps it.
  void kill_sweep(pid_t pid) {
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status));
    sweep_ = -1;
  }

  pid_t sweep_ = -1;
};

TEST_F(ConcurrencyTest, TwoSweepsStartedTogetherIntoOneNewFolder) {
  // Two different sweeps (other time steps), each a second long (its
  // hanging job stopped by the sweep file's time limit), started together.
  write_file(dir_ / "sweep.toml",
             "engines = [\"mujoco:euler\", \"mujoco:rk4\"]\nscenarios = [\"paper\"]\n"
             "dt = [1e-3]\nduration = 0.05\ntimeout = 1\n");
  const std::string fault = "MODALBENCH_TEST_FAULT=mujoco:rk4=hang";
  const std::string command = fmt::format(
      "cd '{0}' && ({1} '{2}' sweep --config sweep.toml --out r >a.out 2>a.err; echo $? >a.rc) & "
      "(cd '{0}' && {1} '{2}' sweep --config sweep.toml --dt 1e-2 --out r >b.out 2>b.err; "
      "echo $? >b.rc) & wait",
      dir_.string(), fault, MODALBENCH_CLI);
  ASSERT_EQ(std::system(command.c_str()), 0);
  const int a = std::stoi(read_text(dir_ / "a.rc"));
  const int b = std::stoi(read_text(dir_ / "b.rc"));
  ASSERT_TRUE((a == 0 && b == 2) || (a == 2 && b == 0)) << a << " " << b;
  const std::string winner = a == 0 ? "a" : "b";
  const std::string loser = a == 0 ? "b" : "a";
  const modalbench::testing::CommandResult refused{2, read_text(dir_ / (loser + ".out")),
                                                   read_text(dir_ / (loser + ".err"))};
  expect_one_line_error(refused, "r: is being written by another modalbench process (pid ");
  // The winner's results, whole: its manifest and its summary, of its jobs.
  const double dt = winner == "a" ? 1e-3 : 1e-2;
  const Json manifest = Json::parse(read_text(dir_ / "r" / "manifest.json"));
  EXPECT_EQ(manifest["inputs"]["dt"], Json::array({dt}));
  const Json summary = Json::parse(read_text(dir_ / "r" / "summary.json"));
  ASSERT_EQ(summary.size(), 2u) << summary.dump();
  for (const Json& row : summary) EXPECT_EQ(row["dt"], dt);
  const auto again = run(fmt::format("sweep --config sweep.toml{} --out r --resume",
                                     winner == "a" ? "" : " --dt 1e-2"));
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("2 jobs (0 to run)"), std::string::npos) << again.err;
}

TEST_F(ConcurrencyTest, AHeldLockIsRefusedNamingThePid) {
  fs::create_directories(dir_ / "r");
  write_file(dir_ / "r" / "notes.txt", "mine\n");
  const auto before = snapshot(dir_ / "r");
  {
    // This test holds the lock, as a sweep would.
    const int fd = ::open((dir_ / "r" / ".modalbench-lock").c_str(), O_RDWR | O_CREAT, 0644);
    ASSERT_GE(fd, 0);
    struct flock l {};
    l.l_type = F_WRLCK;
    l.l_whence = SEEK_SET;
    ASSERT_EQ(::fcntl(fd, F_SETLK, &l), 0);
    const auto r = run(fmt::format("{} --out r", kTwoJobSweep));
    expect_one_line_error(r, fmt::format("r: is being written by another modalbench process (pid "
                                         "{}): one writer per results folder",
                                         ::getpid()));
    ::close(fd);
  }
  expect_all_still_there(before, dir_ / "r");
  EXPECT_FALSE(fs::exists(dir_ / "r" / "manifest.json"));
}

TEST_F(ConcurrencyTest, AKilledSweepLeavesNoStaleLock) {
  const pid_t pid =
      start_hanging_sweep({"sweep", "--engines", "mujoco:euler,mujoco:rk4", "--scenarios", "paper",
                           "--duration", "0.05", "--dt", "1e-3", "--jobs", "1", "--out", "r"});
  ASSERT_TRUE(wait_for(dir_ / "r" / "mujoco-rk4__paper__dt0.001" / "log.txt"));
  kill_sweep(pid);
  // At once: the kernel released the lock with the sweep.
  const auto resumed = run(fmt::format("{} --out r --resume", kTwoJobSweep));
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  const Json summary = Json::parse(read_text(dir_ / "r" / "summary.json"));
  ASSERT_EQ(summary.size(), 2u);
  for (const Json& row : summary) EXPECT_EQ(row["status"], "ok") << row.dump();
}

TEST_F(ConcurrencyTest, MergeAndScoreIntoAFolderBeingWrittenAreRefused) {
  ASSERT_EQ(run(fmt::format("{} --out done", kTwoJobSweep)).exit_code, 0);
  ASSERT_EQ(run("run --engine mujoco:rk4 --scenario paper --dt 1e-3 --set duration=0.05 "
                "--out one")
                .exit_code,
            0);
  const pid_t pid =
      start_hanging_sweep({"sweep", "--engines", "mujoco:euler,mujoco:rk4", "--scenarios", "paper",
                           "--duration", "0.05", "--dt", "1e-3", "--jobs", "1", "--out", "r"});
  ASSERT_TRUE(wait_for(dir_ / "r" / "mujoco-rk4__paper__dt0.001" / "log.txt"));
  const auto sweeping = snapshot(dir_ / "r");
  const auto shard = snapshot(dir_ / "done");
  const std::string held =
      fmt::format("is being written by another modalbench process (pid {}", pid);
  expect_one_line_error(run("merge done --out r"), "r: " + held);
  expect_one_line_error(run("merge r --out merged"), "r: " + held);
  expect_one_line_error(run("score --trajectory one/trajectory.csv --scenario paper --set "
                            "duration=0.05 --name tool:x --out r"),
                        "r: " + held);
  kill_sweep(pid);
  expect_all_still_there(sweeping, dir_ / "r");
  expect_all_still_there(shard, dir_ / "done");
  EXPECT_FALSE(fs::exists(dir_ / "merged"));
  EXPECT_FALSE(fs::exists(dir_ / "r" / "external-tool-x__paper__dt0.001"));
}

}  // namespace
}  // namespace modalbench::adversarial
