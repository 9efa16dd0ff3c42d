// The adversarial suite's fixture: `modalbench` run as a careless or hostile
// user would, in a fresh folder, with a snapshot of every file the user had
// so that a test can assert none was deleted or changed.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "tests/support.h"

namespace modalbench::adversarial {

using Result = modalbench::testing::CommandResult;

/// A sweep of about a second: two variants on one scenario at one dt, 0.05 s
/// each.
inline constexpr const char* kTwoJobSweep =
    "sweep --engines mujoco:euler,mujoco:rk4 --scenarios paper --duration 0.05 --dt 1e-3";

/// What the user has under `root`: every regular file (relative path) with
/// its contents, and every folder (relative path, contents "<folder>"); but
/// not the fixture's captured output (stdout, stderr) nor a results folder's
/// lock file, which is the tool's own and holds its last writer's pid.
inline std::map<std::string, std::string> snapshot(const std::filesystem::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    const std::string rel = std::filesystem::relative(entry.path(), root).string();
    const std::string name = entry.path().filename().string();
    if (name == ".modalbench-lock" || rel == "stdout" || rel == "stderr") continue;
    if (entry.is_directory()) {
      files[rel] = "<folder>";
    } else if (entry.is_regular_file()) {
      files[rel] = modalbench::testing::read_text(entry.path());
    }
  }
  return files;
}

/// Fails for each file or folder of `before` that is missing under `root`
/// or whose contents changed.
inline void expect_all_still_there(const std::map<std::string, std::string>& before,
                                   const std::filesystem::path& root) {
  const auto now = snapshot(root);
  for (const auto& [rel, contents] : before) {
    const auto it = now.find(rel);
    if (it == now.end()) {
      ADD_FAILURE() << rel << " was deleted";
    } else if (it->second != contents) {
      ADD_FAILURE() << rel << " was changed";
    }
  }
}

/// A fresh folder dir_, the current folder while the test runs (so that the
/// commands' relative paths are dir_'s).
class AdversarialTest : public ::testing::Test {
 protected:
  void SetUp() override {
    home_ = std::filesystem::current_path();
    dir_ = modalbench::testing::fresh_test_dir("modalbench-adversarial");
    std::filesystem::current_path(dir_);
  }
  void TearDown() override {
    std::filesystem::current_path(home_);
    std::filesystem::remove_all(dir_);
  }

  /// Runs `modalbench <args>` in dir_ with stdout and stderr captured.
  Result run(const std::string& args) {
    return modalbench::testing::run_command(MODALBENCH_CLI, args, dir_);
  }

  std::filesystem::path dir_;

 private:
  std::filesystem::path home_;
};

}  // namespace modalbench::adversarial
