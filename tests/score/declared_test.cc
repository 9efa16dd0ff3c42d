// Tests what a trajectory file declares of the tool that wrote it
// (docs/results-format.md, section 1): its precision, scheme and nominal
// order read, checked and carried into metrics.json's variant_info and the
// report; every --name that `score` suggests passes the naming rule; a file
// that cannot be read says why.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bench/records/trajectory_header.h"
#include "bench/run/run.h"
#include "bench/score/score.h"
#include "core/integrators.h"
#include "core/names.h"
#include "engines/registry.h"
#include "scenarios/scenario.h"
#include "tests/score/score_support.h"
#include "tests/support.h"

namespace {

using namespace modalbench::score_testing;  // NOLINT: the tests' shared helpers

const std::string kDeclared =
    "# scenario: paper\n# dt: 0.001\n# precision: float\n# scheme: semi-implicit-euler\n"
    "# nominal_order: 1\n";

TEST(ScoreDeclared, PrecisionSchemeAndOrderGoIntoVariantInfo) {
  const fs::path dir = fresh_test_dir("declared_test");
  write_file(dir / "declared.csv", paper_file(10, kDeclared));
  const Json m = score_json(dir / "declared.csv", "--set duration=0.01", dir);
  const Json& v = m["variant_info"];
  EXPECT_EQ(v["precision"], "float");
  EXPECT_EQ(v["scheme"], "semi-implicit-euler");
  EXPECT_EQ(v["nominal_order"], 1);
  // An order is that of a fixed step, the file's dt: the convergence fit
  // takes it as one.
  EXPECT_EQ(v["accuracy"], 0.0);
  EXPECT_EQ(m["external"]["header"]["nominal_order"], "1");
  const auto text = cli(
      fmt::format("score --trajectory '{}' --set duration=0.01", (dir / "declared.csv").string()),
      dir);
  EXPECT_HAS(text.out, "  declares precision float, scheme semi-implicit-euler, nominal order 1\n");

  // A file that declares none of them: unknown, as before these keys were read.
  write_file(dir / "plain.csv", paper_file(10));
  const Json plain = score_json(dir / "plain.csv", "--set duration=0.01", dir);
  for (const char* key : {"precision", "scheme", "nominal_order", "accuracy"}) {
    EXPECT_TRUE(plain["variant_info"][key].is_null()) << key;
  }
  const auto plain_text =
      cli(fmt::format("score --trajectory '{}' --set duration=0.01", (dir / "plain.csv").string()),
          dir);
  EXPECT_EQ(plain_text.out.find("declares"), std::string::npos) << plain_text.out;
  fs::remove_all(dir);
}

TEST(ScoreDeclared, EachValueNotAllowedIsOneLineNamingLineValueAndWhatIs) {
  const fs::path dir = fresh_test_dir("declared_test");
  const std::string head = "# scenario: paper\n# dt: 0.001\n";
  EXPECT_HAS(score_error(paper_file(10, head + "# precision: single\n"), dir),
             "bad.csv: line 3: header precision 'single': must be double or float");
  for (const char* order : {"4.0", "0", "9", "+4", "04", "four", ""}) {
    EXPECT_HAS(score_error(paper_file(10, head + "# nominal_order: " + order + "\n"), dir),
               fmt::format("bad.csv: line 3: header nominal_order '{}': must be a whole number "
                           "from 1 to 8",
                           order));
  }
  EXPECT_HAS(score_error(paper_file(10, head + "# scheme: rk4\n"), dir),
             "bad.csv: line 3: header scheme 'rk4': must be one of semi-implicit-euler, "
             "semi-implicit-euler-positions-first, explicit-runge-kutta, other");
  EXPECT_HAS(score_error(
                 paper_file(10, head + "# scheme: semi-implicit-euler\n# nominal_order: 2\n"), dir),
             "bad.csv: line 4: header nominal_order 2 contradicts scheme 'semi-implicit-euler' "
             "(line 3): a semi-implicit Euler step is first order");
  EXPECT_HAS(
      score_error(paper_file(10, head + "# nominal_order: 5\n# scheme: explicit-runge-kutta\n"),
                  dir),
      "bad.csv: line 3: header nominal_order 5 contradicts scheme 'explicit-runge-kutta' (line 4)");
  fs::remove_all(dir);
}

TEST(ScoreDeclared, TheSchemeNamesAreThoseOfEveryVariant) {
  for (const modalbench::Engine* e : modalbench::registered_engines()) {
    for (const modalbench::Variant& v : e->variants) {
      const std::string scheme = modalbench::describe({e, &v}).scheme;
      EXPECT_NE(std::find(std::begin(modalbench::kTrajectorySchemes),
                          std::end(modalbench::kTrajectorySchemes), scheme),
                std::end(modalbench::kTrajectorySchemes))
          << e->name << ":" << v.name << " " << scheme;
    }
  }
}

// Whether "TOOL:VARIANT" is a --name score takes: each part a name of at
// most 64 characters, the tool no engine's.
void expect_takes(const std::string& name) {
  const auto colon = name.find(':');
  ASSERT_NE(colon, std::string::npos) << name;
  const std::string tool = name.substr(0, colon), variant = name.substr(colon + 1);
  EXPECT_TRUE(modalbench::is_name(tool) && tool.size() <= 64) << name;
  EXPECT_TRUE(modalbench::is_name(variant) && variant.size() <= 64) << name;
  for (const modalbench::Engine* e : modalbench::registered_engines()) {
    EXPECT_NE(tool, e->name) << name;
  }
}

TEST(ScoreNames, EverySuggestionPassesTheNamingRule) {
  using modalbench::score::suggested_name;
  EXPECT_EQ(suggested_name("mujoco", "rk4", "MuJoCo 3.3.8 (npm mujoco-js 0.0.7)"),
            "mujoco-MuJoCo-3.3.8-npm-mujoco-js-0.0.7:rk4");
  EXPECT_EQ(suggested_name("My Tool (v2)", "rk 4", "unknown"), "My-Tool-v2:rk-4");
  EXPECT_EQ(suggested_name("mujoco", "euler", "unknown"), "mujoco-external:euler");
  EXPECT_EQ(suggested_name("", "", ""), "external:default");
  EXPECT_EQ(suggested_name("..", "/", ".hidden"), "external:default");
  std::vector<std::string> tools = {"",
                                    ".",
                                    "..",
                                    "...",
                                    "a/b",
                                    "-x-",
                                    "caf\xc3\xa9",
                                    "tab\there",
                                    std::string(200, 'T'),
                                    "MuJoCo 3.3.8",
                                    ".x.",
                                    "x:y"};
  for (const modalbench::Engine* e : modalbench::registered_engines()) tools.emplace_back(e->name);
  const std::vector<std::string> variants = {"rk4", "", "..", "a b", "x/y", std::string(100, 'v')};
  const std::vector<std::string> versions = {"MuJoCo 3.3.8 (npm mujoco-js 0.0.7)",
                                             "",
                                             "unknown",
                                             "...",
                                             "///",
                                             std::string(100, '9'),
                                             "\x01\x02"};
  for (const std::string& t : tools) {
    for (const std::string& v : variants) {
      for (const std::string& version : versions) expect_takes(suggested_name(t, v, version));
    }
  }
}

// The name a one-line error suggests after "e.g. --name ".
std::string suggestion_in(const std::string& error) {
  const std::string cue = "e.g. --name ";
  const auto at = error.find(cue);
  if (at == std::string::npos) return "";
  const auto from = at + cue.size();
  return error.substr(from, error.find(')', from) - from);
}

TEST(ScoreNames, TheNamePrintedIsTakenAsPrinted) {
  const fs::path dir = fresh_test_dir("declared_test");
  for (const std::string& tool_line : {
           std::string("# tool: mujoco\n# version: MuJoCo 3.3.8 (npm mujoco-js 0.0.7)\n"),
           std::string("# tool: My Tool (v2)\n# variant: rk 4\n"),
       }) {
    const std::string err =
        score_error(paper_file(10, "# scenario: paper\n# dt: 0.001\n" + tool_line), dir);
    const std::string name = suggestion_in(err);
    expect_takes(name);
    const auto again = cli(fmt::format("score --trajectory '{}' --set duration=0.01 --name '{}'",
                                       (dir / "bad.csv").string(), name),
                           dir);
    EXPECT_EQ(again.exit_code, 0) << err << again.err;
  }
  fs::remove_all(dir);
}

TEST(ScoreUnreadable, AFileThatCannotBeReadSaysWhy) {
  const fs::path dir = fresh_test_dir("declared_test");
  write_file(dir / "file.csv", paper_file(10));
  // The reason, as the system gives it, follows what the file is called.
  struct Case {
    fs::path path;
    std::string says;
  };
  std::vector<Case> cases = {
      {dir / "missing.csv", "cannot read (No such file or directory)"},
      {dir / "no-folder" / "x.csv", "cannot read (No such file or directory)"},
      {dir / "file.csv" / "x.csv", "cannot read (Not a directory)"},
      {dir, "is a folder, not a trajectory file (a regular file)"},
  };
  if (::geteuid() != 0) {  // root reads a file whatever its mode
    write_file(dir / "closed.csv", paper_file(10));
    fs::permissions(dir / "closed.csv", fs::perms::none);
    cases.push_back({dir / "closed.csv", "cannot read (Permission denied)"});
  }
  for (const Case& c : cases) {
    const auto r =
        cli(fmt::format("score --scenario paper --trajectory '{}'", c.path.string()), dir);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_HAS(r.err, fmt::format("--trajectory {}: {}", c.path.string(), c.says));
  }
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add);
  fs::remove_all(dir);
}

// `paper` with semi-implicit Euler at `dt` over 1 s, each state kept in
// float between steps (as a float engine keeps its bodies), written with
// every digit a float has, under a header declaring float.
std::string float_euler_file(double dt) {
  const modalbench::Scenario s = modalbench::find_scenario("paper");
  std::string text = fmt::format(
      "# tool: example-cxx\n# variant: f32\n# version: 1\n# scenario: paper\n# dt: {}\n"
      "# precision: float\n# scheme: semi-implicit-euler\n# nominal_order: 1\n"
      "t,theta,x,thetadot,xdot\n",
      dt);
  const auto to_float = [](PlanarState q) {
    return PlanarState{static_cast<float>(q.theta), static_cast<float>(q.x),
                       static_cast<float>(q.thetadot), static_cast<float>(q.xdot)};
  };
  PlanarState q = to_float(s.initial_state());
  const int steps = static_cast<int>(std::lround(1.0 / dt));
  for (int k = 0; k <= steps; ++k) {
    if (k > 0)
      q = to_float(modalbench::semi_implicit_euler_step(s.parameters, q, dt, (k - 1) * dt));
    text +=
        fmt::format("{},{:.9g},{:.9g},{:.9g},{:.9g}\n", k * dt, q.theta, q.x, q.thetadot, q.xdot);
  }
  return text;
}

TEST(ScoreDeclaredReport, TheReportShowsTheDeclaredPrecisionSchemeAndOrder) {
  const fs::path dir = fresh_test_dir("declared_test");
  const fs::path results = dir / "results";
  const auto sweep = cli(fmt::format("sweep --engines mujoco:euler --scenarios paper --dt "
                                     "4e-3,2e-3,1e-3 --duration 1 --jobs 1 --out '{}'",
                                     results.string()),
                         dir);
  ASSERT_EQ(sweep.exit_code, 0) << sweep.err;
  for (const char* dt : {"0.004", "0.002", "0.001"}) {
    // The worked example's RK4, declared as what it is.
    const fs::path rk4 = dir / fmt::format("rk4_{}.csv", dt);
    ASSERT_EQ(python(fmt::format("--scenario paper --set duration=1 --set dt={} --out '{}'", dt,
                                 rk4.string()),
                     dir)
                  .exit_code,
              0);
    write_file(rk4, "# precision: double\n# scheme: explicit-runge-kutta\n# nominal_order: 4\n" +
                        read_text(rk4));
    const fs::path f32 = dir / fmt::format("f32_{}.csv", dt);
    write_file(f32, float_euler_file(std::stod(dt)));
    for (const fs::path& file : {rk4, f32}) {
      const auto r = cli(fmt::format("score --trajectory '{}' --set duration=1 --out '{}'",
                                     file.string(), results.string()),
                         dir);
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
  }
  const auto report =
      cli(fmt::format("report '{}' --out '{}'", results.string(), (dir / "report").string()), dir);
  ASSERT_EQ(report.exit_code, 0) << report.err;
  const std::string readme = read_text(dir / "report" / "README.md");
  // The variants' table, the order table and the precision verdict.
  EXPECT_HAS(readme,
             "| example-python:rk4 (external) | - | an explicit Runge-Kutta method | 4 | double | "
             "fixed dt |");
  EXPECT_HAS(readme,
             "| example-cxx:f32 (external) | - | semi-implicit (symplectic) Euler, "
             "velocities first | 1 | float | fixed dt |");
  EXPECT_HAS(readme, "| example-python:rk4 (external) | 4 |");
  EXPECT_HAS(readme, "in float: example-cxx:f32 (external)");
  // The float variant beside the double variants of its order.
  EXPECT_HAS(readme, "| example-cxx:f32 (external) | float |");
  EXPECT_HAS(readme, "| mujoco:euler | double |");
  fs::remove_all(dir);
}

}  // namespace
