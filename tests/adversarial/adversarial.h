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

/// Every regular file under `root` (relative path) with its contents, and
/// every folder (relative path, contents "<folder>").
inline std::map<std::string, std::string> snapshot(const std::filesystem::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    const std::string rel = std::filesystem::relative(entry.path(), root).string();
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

class AdversarialTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = modalbench::testing::fresh_test_dir("modalbench-adversarial"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// Runs `modalbench <args>` in dir_ with stdout and stderr captured.
  Result run(const std::string& args) {
    return modalbench::testing::run_command(MODALBENCH_CLI, args, dir_);
  }

  std::filesystem::path dir_;
};

}  // namespace modalbench::adversarial
