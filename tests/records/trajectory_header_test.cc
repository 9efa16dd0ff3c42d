// A trajectory file's header as a record (bench/records/trajectory_header.h):
// its lines read into the keys score uses, written back unchanged, comments
// told apart from entries, and each kind of damage named by file and line.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "bench/records/trajectory_header.h"
#include "core/error.h"

namespace modalbench {
namespace {

using Lines = std::vector<std::pair<std::size_t, std::string>>;

// The `#` lines of `text`, numbered from 1.
Lines lines_of(const std::string& text) {
  Lines out;
  std::size_t start = 0, number = 0;
  while (start < text.size()) {
    const auto end = text.find('\n', start);
    out.emplace_back(++number, text.substr(start, end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

std::string error_of(const std::string& text) {
  try {
    read_trajectory_header(lines_of(text), "f.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TrajectoryHeader, ReadsTheKeysScoreUsesWithTheirLines) {
  const TrajectoryHeader h = read_trajectory_header(lines_of("# format_version: 1\n"
                                                             "#   tool  :  example-python  \n"
                                                             "# variant: rk4\n"
                                                             "# a comment without a key\n"
                                                             "# Prose, with: a colon\n"
                                                             "# version: python 3.11: final\n"
                                                             "# scenario: paper\n"
                                                             "# dt: 1e-3\n"
                                                             "# solver_tolerance: 1e-9\n"),
                                                    "f.csv");
  EXPECT_EQ(h.format_version, 1);
  ASSERT_TRUE(h.tool && h.variant && h.version && h.scenario && h.dt);
  EXPECT_EQ(h.tool->value, "example-python");
  EXPECT_EQ(h.tool->line, 2u);
  EXPECT_EQ(h.variant->value, "rk4");
  EXPECT_EQ(h.version->value, "python 3.11: final");
  EXPECT_EQ(h.version->line, 6u);
  EXPECT_EQ(h.scenario->value, "paper");
  EXPECT_EQ(h.dt->value, "1e-3");
  EXPECT_EQ(h.dt->line, 8u);
  // Every entry is kept, comments are not.
  const TextFields expected = {{"format_version", "1"},     {"tool", "example-python"},
                               {"variant", "rk4"},          {"version", "python 3.11: final"},
                               {"scenario", "paper"},       {"dt", "1e-3"},
                               {"solver_tolerance", "1e-9"}};
  EXPECT_EQ(h.fields(), expected);
}

TEST(TrajectoryHeader, KeysItLacksAreNone) {
  const TrajectoryHeader h = read_trajectory_header(lines_of("# scenario: stiff\n"), "f.csv");
  EXPECT_EQ(h.format_version, kTrajectoryFormatVersion);
  EXPECT_FALSE(h.tool || h.variant || h.version || h.dt);
  ASSERT_TRUE(h.scenario);
  EXPECT_EQ(h.scenario->value, "stiff");
  EXPECT_TRUE(read_trajectory_header({}, "f.csv").entries.empty());
}

TEST(TrajectoryHeader, WrittenAndReadBackUnchanged) {
  const TrajectoryHeader h = read_trajectory_header(
      lines_of("#tool:x\n# variant :  y z \n# empty:\n# dt: 0.001\n"), "f.csv");
  const std::string text = trajectory_header_text(h);
  EXPECT_EQ(text, "# tool: x\n# variant: y z\n# empty: \n# dt: 0.001\n");
  const TrajectoryHeader back = read_trajectory_header(lines_of(text), "f.csv");
  EXPECT_EQ(back.fields(), h.fields());
  EXPECT_EQ(trajectory_header_text(back), text);
  ASSERT_TRUE(back.variant);
  EXPECT_EQ(back.variant->value, "y z");
}

TEST(TrajectoryHeader, EachKindOfDamageIsNamed) {
  EXPECT_EQ(error_of("# scenario: paper\n# dt: 0.001\n# scenario: stiff\n"),
            "f.csv: line 3: header key 'scenario' given twice (first on line 1)");
  EXPECT_EQ(error_of("# format_version: 2\n"),
            "f.csv: line 1: format_version '2': this modalbench reads format 1");
  EXPECT_EQ(error_of("# dt: 0.001\n# format_version: one\n"),
            "f.csv: line 2: format_version 'one': this modalbench reads format 1");
  // A key of other characters is prose, not an entry, and so no repeat.
  EXPECT_EQ(error_of("# Scenario: paper\n# scenario: paper\n"), "");
}

TEST(TrajectoryHeader, ReadsTheDeclaredSchemeWithItsLines) {
  const TrajectoryHeader h = read_trajectory_header(
      lines_of("# precision: float\n# scheme: explicit-runge-kutta\n# nominal_order:  4 \n"),
      "f.csv");
  ASSERT_TRUE(h.precision && h.scheme && h.nominal_order && h.order);
  EXPECT_EQ(h.precision->value, "float");
  EXPECT_EQ(h.scheme->line, 2u);
  EXPECT_EQ(*h.order, 4);
  for (const char* scheme : kTrajectorySchemes) {
    EXPECT_EQ(error_of(fmt::format("# scheme: {}\n# nominal_order: 1\n", scheme)), "") << scheme;
  }
  EXPECT_EQ(error_of("# scheme: other\n# nominal_order: 8\n"), "");
  const TrajectoryHeader none = read_trajectory_header(lines_of("# tool: x\n"), "f.csv");
  EXPECT_FALSE(none.precision || none.scheme || none.nominal_order || none.order);
}

TEST(TrajectoryHeader, EachDeclaredValueNotAllowedIsNamed) {
  EXPECT_EQ(error_of("# tool: x\n# precision: Double\n"),
            "f.csv: line 2: header precision 'Double': must be double or float (the type the "
            "tool computes in)");
  EXPECT_EQ(error_of("# scheme: RK4\n"),
            "f.csv: line 1: header scheme 'RK4': must be one of semi-implicit-euler, "
            "semi-implicit-euler-positions-first, explicit-runge-kutta, other");
  EXPECT_EQ(error_of("# nominal_order: 10\n"),
            "f.csv: line 1: header nominal_order '10': must be a whole number from 1 to 8 (the "
            "order in dt of the tool's fixed-step scheme)");
  EXPECT_EQ(error_of("# nominal_order: 2\n# scheme: semi-implicit-euler-positions-first\n"),
            "f.csv: line 1: header nominal_order 2 contradicts scheme "
            "'semi-implicit-euler-positions-first' (line 2): a semi-implicit Euler step is first "
            "order");
}

}  // namespace
}  // namespace modalbench
