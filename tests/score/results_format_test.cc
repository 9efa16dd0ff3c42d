// Tests docs/results-format.md against the files the code writes: its
// metrics.json table lists exactly the fields of real metrics.json files
// (a run of an engine in reduced coordinates, one in maximal coordinates,
// a scored trajectory), and its summary table exactly the columns of a real
// sweep's summary.csv (in order) and the fields of its summary.json.
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bench/run/run_files.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using modalbench::testing::fresh_test_dir;
using modalbench::testing::read_text;
using modalbench::testing::run_command;

const fs::path kSource = MODALBENCH_SOURCE_DIR;

// "a.{b,c}.{d,e}" -> a.b.d, a.b.e, a.c.d, a.c.e.
std::vector<std::string> expand_braces(const std::string& name) {
  const auto open = name.find('{');
  if (open == std::string::npos) return {name};
  const auto close = name.find('}', open);
  std::vector<std::string> out;
  std::stringstream alternatives(name.substr(open + 1, close - open - 1));
  for (std::string a; std::getline(alternatives, a, ',');) {
    for (const std::string& rest : expand_braces(name.substr(close + 1))) {
      out.push_back(name.substr(0, open) + a + rest);
    }
  }
  return out;
}

// One row of a table in a section of the page: its cells, trimmed.
using Row = std::vector<std::string>;

std::vector<Row> section_table(const std::string& heading) {
  const std::string doc = read_text(kSource / "docs" / "results-format.md");
  const auto start = doc.find("\n" + heading);
  EXPECT_NE(start, std::string::npos) << "docs/results-format.md has no '" << heading << "'";
  if (start == std::string::npos) return {};
  const auto end = doc.find("\n## ", start + 1);
  std::istringstream in(doc.substr(start, end - start));
  std::vector<Row> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    Row row;
    std::stringstream cells(line.substr(1));
    for (std::string cell; std::getline(cells, cell, '|');) {
      const auto b = cell.find_first_not_of(' ');
      const auto e = cell.find_last_not_of(' ');
      row.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
    }
    rows.push_back(row);
  }
  return rows;
}

// The first cell's name(s): `a.{b,c}` -> a.b, a.c.
std::vector<std::string> names(const Row& row) {
  const std::string& cell = row.front();
  return expand_braces(cell.substr(1, cell.find('`', 1) - 1));
}

// Every leaf of `j` as a dotted path; an object member that is null, a
// number, text, a boolean or an array is a leaf.
void leaves(const Json& j, const std::string& prefix, std::set<std::string>& out) {
  if (!j.is_object()) {
    out.insert(prefix);
    return;
  }
  if (j.empty() && !prefix.empty()) out.insert(prefix + ".*");  // free-form, empty here
  for (const auto& [key, value] : j.items()) {
    leaves(value, prefix.empty() ? key : prefix + "." + key, out);
  }
}

// Whether `leaf` is documented: listed, or under a documented `.*` object,
// or a null that stands for a documented object.
bool documented(const std::string& leaf, const std::set<std::string>& doc) {
  if (doc.count(leaf) != 0) return true;
  for (const std::string& d : doc) {
    if (d.size() > 2 && d.ends_with(".*") && leaf.rfind(d.substr(0, d.size() - 1), 0) == 0) {
      return true;
    }
    if (d.size() > 2 && d.ends_with(".*") && leaf == d) return true;
    if (d.rfind(leaf + ".", 0) == 0) return true;  // a null object
  }
  return false;
}

bool written(const std::string& doc_name, const std::set<std::string>& leaves_seen) {
  for (const std::string& l : leaves_seen) {
    if (l == doc_name) return true;
    if (doc_name.ends_with(".*") && l.rfind(doc_name.substr(0, doc_name.size() - 1), 0) == 0) {
      return true;
    }
    if (doc_name.ends_with(".*") && l == doc_name) return true;
  }
  return false;
}

Json run_json(const std::string& args, const fs::path& dir) {
  const auto r = run_command(MODALBENCH_CLI, args, dir);
  EXPECT_EQ(r.exit_code, 0) << args << ": " << r.err;
  return r.exit_code == 0 ? Json::parse(r.out) : Json::object();
}

TEST(ResultsFormat, MetricsTableListsExactlyTheFieldsWritten) {
  const fs::path dir = fresh_test_dir("results_format_test");
  // Reduced coordinates (no constraint drift), maximal coordinates (with),
  // the ball joint, and a scored file (the external fields).
  std::set<std::string> seen;
  leaves(run_json("run --engine mujoco:euler --scenario paper --duration 0.1 --json", dir), "",
         seen);
  leaves(run_json("run --engine ode:quickstep --scenario damped --duration 0.1 --json", dir), "",
         seen);
  // The ball joint's own fields (phi, the joint, the spin, the precession).
  leaves(run_json("run --engine mujoco:euler --scenario spherical --duration 0.5 --json", dir), "",
         seen);
  const fs::path file = dir / "t.csv";
  {
    std::ofstream out(file);
    out << "# scenario: paper\n# tool: doc-test\n# note: kept\n"
           "t,theta,x,thetadot,xdot\n0,0.08726646259971647,0.02,0,0\n"
           "0.001,0.0872,0.02,0,0\n";
  }
  leaves(run_json(fmt::format("score --trajectory '{}' --set duration=0.002 --json", file.string()),
                  dir),
         "", seen);
  ASSERT_GT(seen.size(), 50u);

  std::set<std::string> doc;
  for (const Row& row : section_table("## 2. metrics.json")) {
    for (const std::string& n : names(row)) doc.insert(n);
  }
  ASSERT_GT(doc.size(), 40u);
  for (const std::string& leaf : seen) {
    EXPECT_TRUE(documented(leaf, doc))
        << "metrics.json's '" << leaf << "' is not in docs/results-format.md section 2";
  }
  for (const std::string& d : doc) {
    EXPECT_TRUE(written(d, seen)) << "docs/results-format.md section 2 lists '" << d
                                  << "', which no metrics.json has";
  }
  fs::remove_all(dir);
}

TEST(ResultsFormat, SummaryTableListsExactlyTheColumnsWritten) {
  const fs::path dir = fresh_test_dir("results_format_test");
  const auto r = run_command(MODALBENCH_CLI,
                             fmt::format("sweep --engines mujoco:euler --scenarios paper --dt 1e-3 "
                                         "--duration 0.1 --jobs 1 --out '{}'",
                                         (dir / "results").string()),
                             dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = read_text(dir / "results" / "summary.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  std::vector<std::string> doc_csv;
  std::set<std::string> doc_json;
  for (const Row& row : section_table("## 3. summary.csv and summary.json")) {
    ASSERT_GE(row.size(), 2u);
    for (const std::string& n : names(row)) {
      doc_json.insert(n);
      if (row[1] == "both") doc_csv.push_back(n);
    }
  }
  EXPECT_EQ(header, fmt::format("{}", fmt::join(doc_csv, ",")))
      << "summary.csv's header against docs/results-format.md section 3, in order";
  const Json rows = Json::parse(read_text(dir / "results" / "summary.json"));
  ASSERT_EQ(rows.size(), 1u);
  std::set<std::string> keys;
  for (const auto& [k, v] : rows[0].items()) keys.insert(k);
  EXPECT_EQ(keys, doc_json) << "summary.json's fields against docs/results-format.md section 3";
  EXPECT_EQ(rows[0]["format_version"], modalbench::kResultsFormatVersion);
  const Json manifest = Json::parse(read_text(dir / "results" / "manifest.json"));
  EXPECT_EQ(manifest["format_version"], modalbench::kResultsFormatVersion);
  // The page states the version the code writes.
  EXPECT_NE(read_text(kSource / "docs" / "results-format.md")
                .find(fmt::format("**Format version: {}.**", modalbench::kResultsFormatVersion)),
            std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
