// Tests the repository as a reader finds it: every tracked file stands on
// the project's own documents (none cites material a clone does not carry),
// every relative link of the documentation leads somewhere, the README and
// the engine guide stay short, and CONTRIBUTING.md's layout table names
// exactly the folders the tree has.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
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
  // in their READMEs and docs/engine-traps.md; a clone has nothing else.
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

// The folders of CONTRIBUTING.md's layout table: the first cell of each row
// under "## Layout", each a `folder/` in backquotes; several may share a row.
std::set<std::string> layout_folders() {
  const std::string readme = read_text(kSource / "CONTRIBUTING.md");
  const auto start = readme.find("\n## Layout\n");
  EXPECT_NE(start, std::string::npos) << "CONTRIBUTING.md has no ## Layout section";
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

TEST(Docs, LayoutTableNamesEveryFolderOfTheTree) {
  const std::vector<std::string> files = tracked_files();
  if (files.empty()) GTEST_SKIP() << "not a git work tree: no tracked files to check";
  std::set<std::string> tree;
  for (const std::string& f : files) {
    for (fs::path p = fs::path(f).parent_path(); !p.empty(); p = p.parent_path()) {
      tree.insert(p.string());
    }
  }
  // One row, engines/<name>/, stands for every engine's folder (engines/external/,
  // the harness's side of external engines, has its own).
  std::set<std::string> expected;
  for (const std::string& d : tree) {
    const bool engine =
        d.starts_with("engines/") && d.find('/', 8) == std::string::npos && d != "engines/external";
    expected.insert(engine ? "engines/<name>" : d);
  }
  const std::set<std::string> table = layout_folders();
  for (const std::string& d : expected) {
    EXPECT_TRUE(table.count(d)) << "CONTRIBUTING.md's layout table lacks `" << d << "/`";
  }
  for (const std::string& d : table) {
    EXPECT_TRUE(expected.count(d))
        << "CONTRIBUTING.md's layout table names `" << d << "/`, which the tree does not have";
  }
}

// The lines of a file, counted as `wc -l` does.
long line_count(const std::string& path) {
  const std::string text = read_text(kSource / path);
  return static_cast<long>(std::count(text.begin(), text.end(), '\n'));
}

TEST(Docs, ReadmeAndEngineGuideStayShort) {
  // A newcomer's first page and the steps of adding an engine; reference
  // material belongs in the other pages of docs/.
  EXPECT_LE(line_count("README.md"), 220);
  EXPECT_LE(line_count("docs/adding-an-engine.md"), 320);
}

TEST(Docs, CiRunsTheReadmesTestCommand) {
  const std::string command = "bash scripts/install-deps.sh && cmake --workflow --preset release";
  EXPECT_NE(read_text(kSource / "README.md").find("\n" + command + "\n"), std::string::npos)
      << "README.md lacks its test command: " << command;
  EXPECT_NE(read_text(kSource / ".ci/run").find("\n" + command + "\n"), std::string::npos)
      << ".ci/run does not run the README's test command: " << command;
}

// Markdown without its fenced code blocks and inline code spans (each span
// kept as one "x", so that words around it stay apart), line by line.
std::vector<std::string> prose_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  bool fence = false;
  for (std::string line; std::getline(in, line);) {
    const auto first = line.find_first_not_of(' ');
    if (first != std::string::npos && line.compare(first, 3, "```") == 0) {
      fence = !fence;
      lines.emplace_back();
      continue;
    }
    if (fence) {
      lines.emplace_back();
      continue;
    }
    std::string out;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const auto close = line[i] == '`' ? line.find('`', i + 1) : std::string::npos;
      if (close == std::string::npos) {
        out += line[i];
      } else {
        out += 'x';
        i = close;
      }
    }
    lines.push_back(out);
  }
  return lines;
}

// GitHub's anchor of a heading: lower case, every character but letters,
// digits, spaces, '-' and '_' dropped, spaces made '-'; a link's text stands
// for the link. Bytes of multi-byte characters are kept as letters.
std::string anchor_of(const std::string& heading) {
  std::string text;
  for (std::size_t i = 0; i < heading.size(); ++i) {
    if (heading.compare(i, 2, "](") == 0) {  // skip a link's target
      i = heading.find(')', i);
      if (i == std::string::npos) break;
      continue;
    }
    text += heading[i];
  }
  std::string anchor;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80 || std::isalnum(u) || c == '-' || c == '_') {
      anchor += static_cast<char>(std::tolower(u));
    } else if (c == ' ') {
      anchor += '-';
    }
  }
  return anchor;
}

// The anchors a Markdown file's headings give, with GitHub's "-1", "-2"
// for a heading that repeats.
std::set<std::string> anchors_of(const std::string& text) {
  std::set<std::string> anchors;
  std::map<std::string, int> seen;
  std::istringstream in(text);
  bool fence = false;
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with("```")) fence = !fence;
    if (fence || !line.starts_with("#")) continue;
    const auto hashes = line.find_first_not_of('#');
    if (hashes == std::string::npos || hashes > 6 || line[hashes] != ' ') continue;
    const std::string a = anchor_of(line.substr(hashes + 1));
    const int n = seen[a]++;
    anchors.insert(n == 0 ? a : fmt::format("{}-{}", a, n));
  }
  return anchors;
}

// The targets of a Markdown file's links, `[text](target)` and
// `![alt](target)`, outside code, with the line each is on (a link's text
// may span lines; its target may not).
std::vector<std::pair<int, std::string>> link_targets(const std::string& text) {
  std::vector<std::pair<int, std::string>> targets;
  const std::vector<std::string> lines = prose_lines(text);
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::string& line = lines[n];
    for (auto at = line.find("]("); at != std::string::npos; at = line.find("](", at + 2)) {
      const auto close = line.find(')', at + 2);
      if (close == std::string::npos) continue;
      const std::string target = line.substr(at + 2, close - at - 2);
      if (target.empty() || target.find(' ') != std::string::npos) continue;
      targets.emplace_back(static_cast<int>(n + 1), target);
    }
  }
  return targets;
}

TEST(Docs, EveryRelativeLinkOfTheDocumentationResolves) {
  const std::vector<std::string> files = tracked_files();
  if (files.empty()) GTEST_SKIP() << "not a git work tree: no tracked files to check";
  // A link resolves to a tracked file, or to a folder holding one.
  std::set<std::string> tree(files.begin(), files.end());
  for (const std::string& f : files) {
    for (fs::path p = fs::path(f).parent_path(); !p.empty(); p = p.parent_path()) {
      tree.insert(p.string());
    }
  }
  int checked = 0;
  for (const std::string& f : files) {
    if (!f.ends_with(".md")) continue;
    const std::string text = read_text(kSource / f);
    for (const auto& [line, target] : link_targets(text)) {
      if (target.find("://") != std::string::npos || target.starts_with("mailto:")) continue;
      const auto hash = target.find('#');
      const std::string path = target.substr(0, hash);
      const std::string anchor = hash == std::string::npos ? "" : target.substr(hash + 1);
      std::string resolved = f;
      if (!path.empty()) {
        resolved = (fs::path(f).parent_path() / path).lexically_normal().string();
        if (resolved.ends_with("/")) resolved.pop_back();
      }
      ++checked;
      const bool exists = tree.count(resolved) > 0;
      EXPECT_TRUE(exists) << f << ":" << line << " links to " << target
                          << ", which is not in the tree (" << resolved << ")";
      if (!exists || anchor.empty() || !resolved.ends_with(".md")) continue;
      const std::set<std::string> anchors =
          resolved == f ? anchors_of(text) : anchors_of(read_text(kSource / resolved));
      EXPECT_TRUE(anchors.count(anchor))
          << f << ":" << line << " links to " << target << ", but " << resolved
          << " has no heading with the anchor #" << anchor;
    }
  }
  // The README alone has dozens; none found means the parser is broken.
  EXPECT_GT(checked, 50);
}

}  // namespace
