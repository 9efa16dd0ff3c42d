// Readers that cannot hang or blow up (issue 28, item 5): every command that
// reads a file, given a FIFO, a device or a folder in its place, a file past
// its kind's cap, a NUL inside a number, a million columns or JSON nested
// without end, exits 2 at once with one line naming the file, and leaves the
// user's files as they were. Each command runs under `timeout` so that a
// reader that blocks fails the test instead of hanging the suite.
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "tests/adversarial/adversarial.h"
#include "tests/support.h"

namespace modalbench::adversarial {
namespace {

namespace fs = std::filesystem;
using modalbench::testing::expect_one_line_error;
using modalbench::testing::read_text;

// What `timeout` exits with when the command ran out of time.
constexpr int kTimedOut = 124;

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// The results folder's one job folder.
fs::path job_folder(const fs::path& results) {
  for (const auto& entry : fs::directory_iterator(results)) {
    if (entry.is_directory() && fs::exists(entry.path() / "trajectory.csv")) return entry.path();
  }
  ADD_FAILURE() << "no job folder in " << results;
  return results;
}

class ReadersTest : public AdversarialTest {
 protected:
  // One tiny sweep for the whole suite, copied into each test's folder.
  static void SetUpTestSuite() {
    sweep_ = fs::temp_directory_path() / fmt::format("modalbench-readers-{}-sweep", ::getpid());
    fs::remove_all(sweep_);
    fs::create_directories(sweep_);
    const Result r =
        modalbench::testing::run_command(MODALBENCH_CLI, sweep_args(sweep_ / "results"), sweep_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(sweep_); }

  static std::string sweep_args(const fs::path& out) {
    return fmt::format(
        "sweep --engines mujoco:rk4 --scenarios paper --dt 0.01 --duration 0.05 --out '{}'",
        out.string());
  }

  // The user's files are under user_ (what the snapshots cover); the
  // command's stdout and stderr go to dir_.
  void SetUp() override {
    AdversarialTest::SetUp();
    user_ = dir_ / "user";
    results_ = user_ / "results";
    fs::create_directories(user_);
    fs::copy(sweep_ / "results", results_, fs::copy_options::recursive);
    fifo_ = user_ / "pipe.json";
    ASSERT_EQ(::mkfifo(fifo_.c_str(), 0644), 0);
    folder_ = user_ / "folder.json";
    fs::create_directory(folder_);
    bench_ = user_ / "bench.json";
    write_file(bench_,
               R"({"context": {}, "benchmarks": [{"name": "step/mujoco:rk4/paper/dt=0.01",)"
               R"( "run_type": "iteration", "cpu_time": 100, "time_unit": "ns", "dt": 0.01}]})");
  }

  /// `modalbench <args>` under a time-out: a reader that blocks ends the
  /// command (exit 124) instead of the suite.
  Result run_timed(const std::string& args, int seconds = 20) {
    return modalbench::testing::run_command(
        "timeout", fmt::format("{} '{}' {}", seconds, MODALBENCH_CLI, args), dir_);
  }

  /// Runs `args`, expecting the one-line refusal naming `fragment`, in time,
  /// with every file the user had still there (the FIFO and the folder too).
  void expect_refused(const std::string& args, const std::string& fragment) {
    SCOPED_TRACE(args);
    const auto before = snapshot(user_);
    const Result r = run_timed(args);
    ASSERT_NE(r.exit_code, kTimedOut) << "timed out: a reader blocked";
    expect_one_line_error(r, fragment);
    expect_all_still_there(before, user_);
    EXPECT_TRUE(fs::is_fifo(fifo_));
    EXPECT_TRUE(fs::is_directory(folder_));
  }

  /// Runs `args` on a results folder with a damaged file that the command
  /// reports and works around (`report` lists it as missing, `merge` leaves
  /// the job out, `sweep --resume` runs it again): it ends in time, says
  /// `fragment`, and leaves the user's files as they were (but for those a
  /// resume writes anew, when `resumes`).
  void expect_named_in_time(const std::string& args, const std::string& fragment,
                            bool resumes = false) {
    SCOPED_TRACE(args);
    const auto before = snapshot(user_);
    const Result r = run_timed(args);
    ASSERT_NE(r.exit_code, kTimedOut) << "timed out: a reader blocked";
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
    if (!resumes) expect_all_still_there(before, user_);
  }

  /// The three things that are not a regular file, each with the words
  /// that name what it is.
  std::vector<std::pair<std::string, std::string>> not_files() const {
    return {{fifo_.string(), "is a FIFO (named pipe)"},
            {"/dev/zero", "is a character device"},
            {folder_.string(), "is a folder"}};
  }

  static fs::path sweep_;
  fs::path user_, results_, fifo_, folder_, bench_;
};

fs::path ReadersTest::sweep_;

// `timing`, `compare --bench-*`, `report --bench`, `cost` and
// `workprecision` read a benchmark JSON.
TEST_F(ReadersTest, ABenchmarkJsonThatIsNotAFileIsRefusedAtOnce) {
  const std::string r = results_.string();
  for (const auto& [path, what] : not_files()) {
    for (const std::string& args :
         {fmt::format("timing '{}'", path),
          fmt::format("compare '{}' '{}' --bench-before '{}' --bench-after '{}'", r, r, path,
                      bench_.string()),
          fmt::format("compare '{}' '{}' --bench-before '{}' --bench-after '{}'", r, r,
                      bench_.string(), path),
          fmt::format("report '{}' --bench '{}' --out '{}'", r, path, (user_ / "report").string()),
          fmt::format("cost '{}' --bench '{}'", r, path),
          fmt::format("workprecision '{}' --bench '{}' --out '{}'", r, path,
                      (user_ / "wp.csv").string())}) {
      expect_refused(args, path + ": " + what);
    }
    EXPECT_FALSE(fs::exists(user_ / "report"));
    EXPECT_FALSE(fs::exists(user_ / "wp.csv"));
  }
}

// A scenario file, a sweep file and a trajectory to score.
TEST_F(ReadersTest, InputFilesThatAreNotFilesAreRefusedAtOnce) {
  for (const auto& [path, what] : not_files()) {
    expect_refused(fmt::format("run --engine mujoco:rk4 --scenario '{}' --out '{}'", path,
                               (user_ / "run").string()),
                   path + ": " + what);
    expect_refused(fmt::format("sweep --config '{}' --out '{}'", path, (user_ / "x").string()),
                   "--config " + path + ": " + what);
    expect_refused(fmt::format("score --scenario paper --trajectory '{}'", path),
                   "--trajectory " + path + ": " + what);
  }
}

// A FIFO, a device or a folder where a results folder has summary.json:
// `cost` refuses it naming the file; `report` rebuilds the summary from the
// job folders and lists the file as missing, in time.
TEST_F(ReadersTest, ASummaryThatIsNotAFileIsNamedAtOnce) {
  const fs::path summary = results_ / "summary.json";
  for (const auto& [path, what] : not_files()) {
    fs::remove_all(summary);
    if (path == fifo_.string()) {
      ASSERT_EQ(::mkfifo(summary.c_str(), 0644), 0);
    } else if (path == folder_.string()) {
      fs::create_directory(summary);
    } else {
      fs::create_symlink(path, summary);
    }
    expect_refused(fmt::format("cost '{}' --bench '{}'", results_.string(), bench_.string()),
                   summary.string() + ": " + what);
    expect_named_in_time(
        fmt::format("report '{}' --out '{}'", results_.string(), (dir_ / "report").string()),
        "report: missing: " + summary.string() + ": " + what);
    fs::remove_all(dir_ / "report");
  }
}

// A FIFO in place of a job's trajectory.csv: `merge` and `sweep --resume`
// end at once, naming it, and leave the folder as it was.
TEST_F(ReadersTest, AFifoInPlaceOfAJobsTrajectoryNeverHangs) {
  const fs::path trajectory = job_folder(results_) / "trajectory.csv";
  fs::remove(trajectory);
  ASSERT_EQ(::mkfifo(trajectory.c_str(), 0644), 0);
  const std::string named = trajectory.string() + ": is a FIFO (named pipe)";
  expect_named_in_time(
      fmt::format("merge '{}' --out '{}'", results_.string(), (dir_ / "merged").string()),
      "merge: left out (not run in the summary): " + job_folder(results_).string() + ": " + named);
  expect_named_in_time(
      fmt::format("report '{}' --out '{}'", results_.string(), (dir_ / "report").string()), named);
  expect_named_in_time(sweep_args(results_) + " --resume", named, true);
  EXPECT_TRUE(fs::is_fifo(trajectory));
}

// A NUL inside a number is no number: `score` names the line and column
// where strtod would have stopped at the NUL and read 1.18e-12.
TEST_F(ReadersTest, ANulInsideANumberOfATrajectoryToScoreIsAnError) {
  // A job's own trajectory, scored as another tool's would be.
  const std::string text = read_text(job_folder(results_) / "trajectory.csv");
  const fs::path file = user_ / "external.csv";
  write_file(file, text);
  const std::string args =
      fmt::format("score --scenario paper --dt 0.01 --trajectory '{}'", file.string());
  ASSERT_EQ(run_timed(args).exit_code, 0) << "the file without its NUL is scored";
  // The second number of line 3 (theta) with a NUL and junk after it.
  const std::size_t line3 = text.find('\n', text.find('\n') + 1) + 1;
  const std::size_t comma = text.find(',', text.find(',', line3) + 1);
  const std::string theta =
      text.substr(text.find(',', line3) + 1, comma - text.find(',', line3) - 1);
  std::string bad = text;
  bad.insert(comma, std::string("\0junk", 5));
  write_file(file, bad);
  expect_refused(args,
                 fmt::format("line 3, column 2 'theta': '{}\\x00junk' is not a number", theta));
  // A stray byte after the number is the same.
  bad = text;
  bad.insert(comma, "x");
  write_file(file, bad);
  expect_refused(args, fmt::format("line 3, column 2 'theta': '{}x' is not a number", theta));
}

// A NUL inside a number of a job's trajectory.csv, which `report` reads for
// its figures: the report lists the file as missing, naming the line and the
// column.
TEST_F(ReadersTest, ANulInsideANumberOfAResultsTrajectoryIsNamed) {
  const fs::path trajectory = job_folder(results_) / "trajectory.csv";
  std::string text = read_text(trajectory);
  const std::size_t line2 = text.find('\n') + 1;
  const std::size_t comma = text.find(',', line2);
  ASSERT_NE(comma, std::string::npos);
  const std::string t = text.substr(line2, comma - line2);
  text.insert(comma, std::string("\0junk", 5));  // after the first number of line 2
  write_file(trajectory, text);
  expect_named_in_time(
      fmt::format("report '{}' --out '{}'", results_.string(), (dir_ / "report").string()),
      fmt::format("report: missing: {}: line 2, column 1: '{}\\x00junk' is not a number",
                  trajectory.string(), t));
}

// The duplicate-column check is linear: a million columns, the last one
// named twice, is refused within the time-out's generous bound.
TEST_F(ReadersTest, AMillionColumnsAreCheckedInLinearTime) {
  std::string header = "t,theta,x,thetadot,xdot";
  for (int c = 0; c < 1'000'000; ++c) header += fmt::format(",c{}", c);
  header += ",c0";
  const fs::path file = user_ / "wide.csv";
  write_file(file, "# scenario: paper\n" + header + "\n");
  const auto before = snapshot(user_);
  const Result r = run_timed(fmt::format("score --dt 0.01 --trajectory '{}'", file.string()), 60);
  ASSERT_NE(r.exit_code, kTimedOut) << "the column check is not linear";
  expect_one_line_error(r, "line 2: column 'c0' named twice");
  expect_all_still_there(before, user_);
}

// A file past its kind's cap is refused before it is read, naming the cap:
// sparse files, so that the test writes nothing to disk.
TEST_F(ReadersTest, FilesPastTheCapAreRefusedNamingIt) {
  // Outside user_: a snapshot would read them.
  const fs::path big = dir_ / "big";
  fs::create_directory(big);
  const fs::path trajectory = big / "huge.csv";
  write_file(trajectory, "");
  fs::resize_file(trajectory, 5ull << 30);
  expect_refused(fmt::format("score --scenario paper --trajectory '{}'", trajectory.string()),
                 "--trajectory " + trajectory.string() +
                     ": is 5368709120 bytes, more than the 4294967296 bytes (4 GiB) a "
                     "trajectory file may hold");
  const fs::path bench = big / "huge.json";
  write_file(bench, "");
  fs::resize_file(bench, 1ull << 30);
  expect_refused(fmt::format("timing '{}'", bench.string()),
                 bench.string() +
                     ": is 1073741824 bytes, more than the 268435456 bytes (256 MiB) a "
                     "benchmark results file may hold");
  EXPECT_EQ(fs::file_size(trajectory), 5ull << 30);
  EXPECT_EQ(fs::file_size(bench), 1ull << 30);
  // A results record past its cap, where summary.json is.
  const fs::path summary = results_ / "summary.json";
  fs::remove(summary);
  fs::create_symlink(bench, summary);
  expect_refused(fmt::format("cost '{}' --bench '{}'", results_.string(), bench_.string()),
                 summary.string() +
                     ": is 1073741824 bytes, more than the 268435456 bytes (256 MiB) a results "
                     "record may hold");
}

// JSON nested without end is refused before it is parsed, naming the file,
// the line and the column.
TEST_F(ReadersTest, DeeplyNestedJsonIsRefusedNamingTheFile) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const fs::path summary = results_ / "summary.json";
  write_file(summary, deep);
  const std::string says = ": line 1, column 65: arrays and objects nested more than 64 deep";
  expect_refused(fmt::format("cost '{}' --bench '{}'", results_.string(), bench_.string()),
                 summary.string() + says);
  expect_named_in_time(
      fmt::format("report '{}' --out '{}'", results_.string(), (dir_ / "report").string()),
      "report: missing: " + summary.string() + says);
  const fs::path bench = user_ / "deep.json";
  const std::string head = "{\"context\": {}, \"benchmarks\": ";
  write_file(bench, head + deep + "}");
  expect_refused(fmt::format("timing '{}'", bench.string()),
                 fmt::format("{}: line 1, column {}: arrays and objects nested more than 64 deep",
                             bench.string(), head.size() + 64));
}

// A benchmark JSON whose cpu_time is text: the file and the field named.
TEST_F(ReadersTest, ABenchmarkFieldOfTheWrongTypeNamesFileAndField) {
  const fs::path bench = user_ / "wrong.json";
  write_file(bench, R"({"context": {}, "benchmarks": [{"name": "step/mujoco:rk4/paper/dt=0.01",)"
                    R"( "run_type": "iteration", "cpu_time": "fast", "time_unit": "ns"}]})");
  expect_refused(fmt::format("timing '{}'", bench.string()),
                 bench.string() + ": benchmarks[0].cpu_time holds \"fast\": must be a number");
  write_file(bench, R"({"context": {}, "benchmarks": [{"name": 7, "cpu_time": 1}]})");
  expect_refused(fmt::format("timing '{}'", bench.string()),
                 bench.string() + ": benchmarks[0].name holds 7: must be text");
}

}  // namespace
}  // namespace modalbench::adversarial
