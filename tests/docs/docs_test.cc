// Tests the repository as a reader finds it: every tracked file stands on
// the project's own documents (none cites material a clone does not carry),
// and the README's layout table names exactly the folders the tree has.
#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using modalbench::testing::read_text;
using modalbench::testing::run_command;

const fs::path kSource = MODALBENCH_SOURCE_DIR;

// The tracked files, relative to the source folder; empty outside a git
// work tree (a source archive), where the test is skipped.
std::vector<std::string> tracked_files() {
  const fs::path dir = modalbench::testing::fresh_test_dir("docs_test");
  const auto r =
      run_command(MODALBENCH_GIT, fmt::format("-C '{}' ls-files", kSource.string()), dir);
  fs::remove_all(dir);
  std::vector<std::string> files;
  if (r.exit_code != 0) return files;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) files.push_back(line);
  }
  return files;
}

// This file names what it forbids; it is the only one that may.
constexpr const char* kThisTest = "tests/docs/docs_test.cc";

TEST(Docs, NoTrackedFileCitesMaterialOutsideTheRepository) {
  const std::vector<std::string> files = tracked_files();
  if (files.empty()) GTEST_SKIP() << "not a git work tree: no tracked files to check";
  // The system's specification is docs/model.md and the engines' traps are
  // in their READMEs and docs/adding-an-engine.md; a clone has nothing else.
  const std::vector<std::string> forbidden = {"shared/", "MODEL.md", "ENGINE-NOTES"};
  for (const std::string& f : files) {
    if (f == kThisTest) continue;
    const std::string text = read_text(kSource / f);
    std::istringstream in(text);
    int n = 0;
    for (std::string line; std::getline(in, line);) {
      ++n;
      for (const std::string& word : forbidden) {
        EXPECT_EQ(line.find(word), std::string::npos)
            << f << ":" << n << " cites '" << word << "': " << line;
      }
    }
  }
}

TEST(Docs, ModelSpecificationIsTracked) {
  const std::vector<std::string> files = tracked_files();
  if (files.empty()) GTEST_SKIP() << "not a git work tree: no tracked files to check";
  EXPECT_NE(std::find(files.begin(), files.end(), "docs/model.md"), files.end());
}

// The folders of README.md's layout table: the first cell of each row under
// "## Layout", each a `folder/` in backquotes; several may share a row.
std::set<std::string> readme_layout_folders() {
  const std::string readme = read_text(kSource / "README.md");
  const auto start = readme.find("\n## Layout\n");
  EXPECT_NE(start, std::string::npos) << "README.md has no ## Layout section";
  if (start == std::string::npos) return {};
  const auto end = readme.find("\n## ", start + 1);
  std::istringstream in(readme.substr(start, end - start));
  std::set<std::string> folders;
  // (No std::regex: GCC 12 warns inside <regex> in the sanitizer build.)
  for (std::string line; std::getline(in, line);) {
    if (!line.starts_with("| `")) continue;
    const std::string first = line.substr(0, line.find('|', 1));
    for (auto open = first.find('`'); open != std::string::npos;) {
      const auto close = first.find('`', open + 1);
      if (close == std::string::npos) break;
      const std::string quoted = first.substr(open + 1, close - open - 1);
      if (quoted.size() > 1 && quoted.back() == '/') {
        folders.insert(quoted.substr(0, quoted.size() - 1));
      }
      open = first.find('`', close + 1);
    }
  }
  return folders;
}

TEST(Docs, ReadmeLayoutTableNamesEveryFolderOfTheTree) {
  const std::vector<std::string> files = tracked_files();
  if (files.empty()) GTEST_SKIP() << "not a git work tree: no tracked files to check";
  std::set<std::string> tree;
  for (const std::string& f : files) {
    for (fs::path p = fs::path(f).parent_path(); !p.empty(); p = p.parent_path()) {
      tree.insert(p.string());
    }
  }
  // One row, engines/<name>/, stands for every engine's folder.
  std::set<std::string> expected;
  for (const std::string& d : tree) {
    const bool engine = d.starts_with("engines/") && d.find('/', 8) == std::string::npos;
    expected.insert(engine ? "engines/<name>" : d);
  }
  const std::set<std::string> table = readme_layout_folders();
  for (const std::string& d : expected) {
    EXPECT_TRUE(table.count(d)) << "README.md's layout table lacks `" << d << "/`";
  }
  for (const std::string& d : table) {
    EXPECT_TRUE(expected.count(d))
        << "README.md's layout table names `" << d << "/`, which the tree does not have";
  }
}

}  // namespace
