// The adversarial suite, output folders: report, merge, compare, frf,
// stability --out and sweep --stability each refuse a folder holding a file
// they did not write (exit 2, one line naming the folder and the file, every
// file still there), replace an earlier output of their kind whole, and
// leave it as it was when building the new one fails.
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "tests/adversarial/adversarial.h"

namespace modalbench::adversarial {
namespace {

namespace fs = std::filesystem;
using modalbench::testing::expect_one_line_error;

// One command writing one output folder: `args` with {} for the folder.
struct Writer {
  std::string name, args, folder;
};

const char* const kMarker = ".modalbench-output";

const std::string kSweep =
    "sweep --engines mujoco:euler --scenarios paper --dt 1e-2 --duration 0.05 --stability";

std::vector<Writer> writers() {
  return {
      {"report", "report results --out {}", "report-out"},
      {"merge", "merge results --out {}", "merge-out"},
      {"compare", "compare results results --out {}", "compare-out"},
      {"frf", "frf --engine mujoco:euler --dt 1e-2 --omega 4.5 --out {}", "frf-out"},
      {"stability", "stability --engine mujoco:euler --set duration=0.05 --out {}",
       "stability-out"},
      {"sweep --stability", kSweep + " --resume --out results", "results/stability/paper"},
  };
}

// Every name under `root`, relative, folders and files.
std::set<std::string> names_under(const fs::path& root) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    out.insert(fs::relative(e.path(), root).string());
  }
  return out;
}

class OutputFoldersTest : public AdversarialTest {
 protected:
  // A tiny sweep with its stability search: the input of the others.
  void SetUp() override {
    AdversarialTest::SetUp();
    const Result r = run(kSweep + " --out results");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  Result write(const Writer& w) { return run(fmt::format(fmt::runtime(w.args), w.folder)); }

  // What a killed or failed build would leave beside the folder.
  void expect_nothing_beside(const Writer& w) {
    for (const auto& e : fs::directory_iterator((dir_ / w.folder).parent_path())) {
      const std::string name = e.path().filename().string();
      EXPECT_TRUE(name.find(".partial-") == std::string::npos &&
                  name.find(".old-") == std::string::npos &&
                  name.find(".tmp-") == std::string::npos)
          << w.name << " left " << e.path();
    }
  }
};

// A file of the user's in the folder, at its top or deeper: refused before
// anything is written, naming the folder and that file; nothing changed.
TEST_F(OutputFoldersTest, AForeignFileIsRefused) {
  for (const Writer& w : writers()) {
    SCOPED_TRACE(w.name);
    const fs::path folder = dir_ / w.folder;
    if (w.name != "sweep --stability") {
      ASSERT_EQ(write(w).exit_code, 0);
    }
    for (const std::string foreign : {"thesis.tex", "data/raw.csv"}) {
      fs::create_directories((folder / foreign).parent_path());
      std::ofstream(folder / foreign) << "mine\n";
      const auto before = snapshot(dir_);
      // The first thing the tool did not write: data/ itself where it
      // writes no data/, else the file.
      const Result r = write(w);
      expect_one_line_error(r, fmt::format("{}: holds ", w.folder));
      EXPECT_NE(r.err.find(fmt::format(": holds {}, which modalbench {} did not write",
                                       fs::exists(folder / kMarker) && w.name == "report"
                                           ? foreign
                                           : foreign.substr(0, foreign.find('/')),
                                       w.name == "sweep --stability" ? "stability" : w.name)),
                std::string::npos)
          << r.err;
      expect_all_still_there(before, dir_);
      fs::remove(folder / foreign);
    }
    fs::remove_all(folder / "data");
  }
}

// A file the tool wrote and the user edited since: refused the same way.
TEST_F(OutputFoldersTest, AnEditedFileIsRefused) {
  for (const Writer& w : writers()) {
    SCOPED_TRACE(w.name);
    const fs::path folder = dir_ / w.folder;
    if (w.name != "sweep --stability") {
      ASSERT_EQ(write(w).exit_code, 0);
    }
    fs::path written;
    for (const auto& e : fs::directory_iterator(folder)) {
      if (e.is_regular_file() && e.path().filename().string()[0] != '.') written = e.path();
    }
    ASSERT_FALSE(written.empty());
    std::ofstream(written, std::ios::app) << "my note\n";
    const auto before = snapshot(dir_);
    expect_one_line_error(
        write(w), fmt::format("holds {}, changed since modalbench", written.filename().string()));
    expect_all_still_there(before, dir_);
  }
}

// A folder of the user's that no command wrote (no marker): refused.
TEST_F(OutputFoldersTest, AUsersFolderIsRefused) {
  for (const Writer& w : writers()) {
    SCOPED_TRACE(w.name);
    const fs::path folder = dir_ / w.folder;
    fs::remove_all(folder);
    fs::create_directories(folder);
    std::ofstream(folder / "report.json") << "{}\n";
    const auto before = snapshot(dir_);
    expect_one_line_error(write(w), "holds report.json and is no earlier modalbench");
    expect_all_still_there(before, dir_);
    fs::remove_all(folder);
  }
}

// An earlier output of the same kind is replaced whole: the folder then
// holds what a run into a new folder writes, and nothing is left beside.
TEST_F(OutputFoldersTest, AnEarlierOutputIsReplacedWhole) {
  for (const Writer& w : writers()) {
    SCOPED_TRACE(w.name);
    const fs::path folder = dir_ / w.folder;
    if (w.name != "sweep --stability") {
      ASSERT_EQ(write(w).exit_code, 0);
    }
    const std::set<std::string> fresh = names_under(folder);
    const Result again = write(w);
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(names_under(folder), fresh);
    expect_nothing_beside(w);
  }
}

// A failure while the new output is built, or once the old one is moved
// aside (a full disk, simulated): the old one is left as it was.
TEST_F(OutputFoldersTest, AFailureLeavesTheOldOutputAsItWas) {
  for (const Writer& w : writers()) {
    if (w.name != "sweep --stability") {
      ASSERT_EQ(write(w).exit_code, 0) << w.name;
    }
    for (const char* stage : {"output=build", "output=swap"}) {
      SCOPED_TRACE(w.name + " " + stage);
      const auto before = snapshot(dir_ / w.folder);
      ::setenv("MODALBENCH_TEST_FAULT", stage, 1);
      const Result r = write(w);
      ::unsetenv("MODALBENCH_TEST_FAULT");
      EXPECT_NE(r.exit_code, 0);
      EXPECT_NE(r.err.find("test fault"), std::string::npos) << r.err;
      EXPECT_EQ(snapshot(dir_ / w.folder), before);
      expect_nothing_beside(w);
    }
  }
}

}  // namespace
}  // namespace modalbench::adversarial
