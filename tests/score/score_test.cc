// Tests `modalbench score` (bench/score/, bench/cli/score.cc) as a user runs
// it: every bad-file case of docs/results-format.md named by line and
// column, truncated and diverged files, every-step and every-Nth sampling,
// run's own trajectory.csv, the Python worked example
// (scripts/example-trajectory.py) against core's own scheme of the same
// kind, and an external job in a sweep's results folder and its report.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bench/run/run.h"
#include "bench/run/run_files.h"
#include "bench/score/score.h"
#include "core/integrators.h"
#include "scenarios/scenario.h"
#include "tests/score/score_support.h"
#include "tests/support.h"

namespace {

using namespace modalbench::score_testing;  // NOLINT: the tests' shared helpers

TEST(ScoreBadFile, AValidFileScores) {
  const fs::path dir = fresh_test_dir("score_test");
  write_file(dir / "good.csv", paper_file(10));
  const Json m = score_json(dir / "good.csv", "--set duration=0.01", dir);
  EXPECT_EQ(m["steps"], 10);
  EXPECT_EQ(m["diverged"], false);
  EXPECT_EQ(m["truncated"], false);
  EXPECT_EQ(m["format_version"], modalbench::kResultsFormatVersion);
  EXPECT_EQ(m["external"]["tool"], "external");
  fs::remove_all(dir);
}

TEST(ScoreBadFile, MissingColumn) {
  const fs::path dir = fresh_test_dir("score_test");
  std::string text = paper_file(10);
  text.replace(text.find("thetadot,xdot"), 13, "thetadot,vx");
  const std::string e = score_error(text, dir);
  EXPECT_HAS(e, "line 3: missing column 'xdot'");
  fs::remove_all(dir);
}

TEST(ScoreBadFile, RepeatedColumn) {
  const fs::path dir = fresh_test_dir("score_test");
  std::string text =
      paper_file(10, "# scenario: paper\n", [](int, std::string& row) { row += ",1"; });
  text.replace(text.find("xdot\n"), 5, "xdot,x\n");
  EXPECT_HAS(score_error(text, dir), "line 2: column 'x' named twice");
  fs::remove_all(dir);
}

TEST(ScoreBadFile, UnparsableNumberNamesLineAndColumn) {
  const fs::path dir = fresh_test_dir("score_test");
  const std::string text =
      paper_file(10, "# scenario: paper\n# dt: 0.001\n", [](int k, std::string& row) {
        if (k == 4) row = row.substr(0, row.rfind(',')) + ",1.2.3";
      });
  // Line 1-2 header, 3 the columns, row k on line 4 + k.
  EXPECT_HAS(score_error(text, dir), "line 8, column 5 'xdot': '1.2.3' is not a number");
  fs::remove_all(dir);
}

TEST(ScoreBadFile, EmptyFieldAndWrongFieldCount) {
  const fs::path dir = fresh_test_dir("score_test");
  EXPECT_HAS(score_error(paper_file(10, "# scenario: paper\n",
                                    [](int k, std::string& row) {
                                      if (k == 2) row.replace(row.find(','), 1, ",,");
                                    }),
                         dir),
             "line 5: 6 fields, the column header (line 2) has 5");
  EXPECT_HAS(score_error(paper_file(10, "# scenario: paper\n",
                                    [](int k, std::string& row) {
                                      if (k == 3) {
                                        row.erase(nth_comma(row, 1) + 1,
                                                  nth_comma(row, 2) - nth_comma(row, 1) - 1);
                                      }
                                    }),
                         dir),
             "line 6, column 2 'theta': '' is not a number");
  fs::remove_all(dir);
}

TEST(ScoreBadFile, NonMonotonicTime) {
  const fs::path dir = fresh_test_dir("score_test");
  const std::string text = paper_file(10, "# scenario: paper\n", [](int k, std::string& row) {
    if (k == 6) row.replace(0, row.find(','), "0.004");
  });
  EXPECT_HAS(score_error(text, dir),
             "line 9, column 1 't': t = 0.004 s does not increase (line 8 has t = 0.005 s)");
  fs::remove_all(dir);
}

TEST(ScoreBadFile, TimeNotFinite) {
  const fs::path dir = fresh_test_dir("score_test");
  const std::string text = paper_file(10, "# scenario: paper\n", [](int k, std::string& row) {
    if (k == 10) row.replace(0, row.find(','), "nan");
  });
  EXPECT_HAS(score_error(text, dir), "line 13, column 1 't': nan is not a finite time");
  fs::remove_all(dir);
}

TEST(ScoreBadFile, NanAmidFiniteRows) {
  const fs::path dir = fresh_test_dir("score_test");
  const std::string text = paper_file(10, "# scenario: paper\n", [](int k, std::string& row) {
    if (k == 4) row = row.substr(0, nth_comma(row, 3)) + ",nan,0";
  });
  EXPECT_HAS(score_error(text, dir),
             "line 7, column 'thetadot': nan amid finite rows (line 8 is finite again)");
  fs::remove_all(dir);
}

TEST(ScoreBadFile, FirstRowNotTheInitialState) {
  const fs::path dir = fresh_test_dir("score_test");
  // theta0 of 5.001 deg: 2e-4 relative, beyond 1e-6.
  std::string text = paper_file(10, "# scenario: paper\n", [](int k, std::string& row) {
    if (k == 0) row = fmt::format("0,{},0.02,0,0", 5.001 * M_PI / 180.0);
  });
  EXPECT_HAS(score_error(text, dir), "line 3, column 'theta': the first row's theta");
  EXPECT_HAS(score_error(text, dir),
             "is not scenario 'paper''s initial state, 0.0872664625997 rad");
  // Six significant digits are enough; the first row at t != 0 is not.
  text = paper_file(10, "# scenario: paper\n", [](int k, std::string& row) {
    if (k == 0) row = "0,0.0872665,0.02,0,0";
  });
  write_file(dir / "six.csv", text);
  EXPECT_EQ(
      cli(fmt::format("score --trajectory '{}' --set duration=0.01", (dir / "six.csv").string()),
          dir)
          .exit_code,
      0);
  text = paper_file(10, "# scenario: paper\n# dt: 0.001\n", [](int k, std::string& row) {
    if (k == 0) row.replace(0, 1, "0.0005");
  });
  EXPECT_HAS(score_error(text, dir), "line 4, column 't': the first row is at t = 0.0005 s");
  fs::remove_all(dir);
}

TEST(ScoreBadFile, HeaderDtDisagreesWithTheTimes) {
  const fs::path dir = fresh_test_dir("score_test");
  // Rows every 1e-3 s, the header says 3e-4: 1e-3 is no whole number of steps.
  EXPECT_HAS(score_error(paper_file(10, "# scenario: paper\n# dt: 0.0003\n"), dir),
             "line 5, column 't': t = 0.001 s is not a whole number of steps of dt = 0.0003 s");
  // A row left out: the interval changes.
  std::string text = paper_file(10, "# scenario: paper\n# dt: 0.001\n");
  const auto at = text.find("\n0.005,");
  text.erase(at, text.find('\n', at + 1) - at);
  EXPECT_HAS(score_error(text, dir),
             "line 9, column 't': t = 0.006 s is step 6 of dt = 0.001 s where the rows so far are "
             "every 1 steps (step 5 expected): the times disagree with dt");
  // --dt against the header.
  EXPECT_HAS(score_error(paper_file(10), dir, "--set duration=0.01 --dt 0.002"),
             "line 2: header dt 0.001 s disagrees with --dt 0.002 s");
  fs::remove_all(dir);
}

TEST(ScoreBadFile, ScenarioAndDurationAndNames) {
  const fs::path dir = fresh_test_dir("score_test");
  // The header's scenario against --scenario.
  EXPECT_HAS(score_error(paper_file(10), dir, "--scenario stiff --set duration=0.01"),
             "line 1: header scenario 'paper' is not --scenario stiff ('stiff')");
  // No scenario anywhere.
  EXPECT_HAS(score_error(paper_file(10, "# dt: 0.001\n"), dir),
             "names no scenario (no '# scenario:' line): give --scenario");
  // A row past the scenario's end.
  EXPECT_HAS(score_error(paper_file(12), dir),
             "line 15, column 't': t = 0.011 s is past scenario 'paper''s duration, 0.01 s");
  // A tool named as an engine of this build.
  EXPECT_HAS(
      score_error(paper_file(10, "# scenario: paper\n# tool: mujoco\n# version: 3.1\n"), dir),
      "line 2: tool 'mujoco' is the name of an engine this modalbench runs itself");
  EXPECT_HAS(score_error(paper_file(10), dir, "--set duration=0.01 --name bad"),
             "--name bad: must be TOOL:VARIANT");
  // A header key twice, another format version.
  EXPECT_HAS(score_error(paper_file(10, "# scenario: paper\n# scenario: paper\n"), dir),
             "line 2: header key 'scenario' given twice (first on line 1)");
  EXPECT_HAS(score_error(paper_file(10, "# scenario: paper\n# format_version: 2\n"), dir),
             "line 2: format_version '2': this modalbench reads format 1");
  // Nothing to score.
  EXPECT_HAS(score_error("# scenario: paper\n", dir), "no column header");
  EXPECT_HAS(score_error("# scenario: paper\nt,theta,x,thetadot,xdot\n", dir),
             "no rows after the column header (line 2)");
  // A folder is not a trajectory file.
  const auto r = cli(fmt::format("score --scenario paper --trajectory '{}'", dir.string()), dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_HAS(r.err, "is a folder, not a trajectory file");
  fs::remove_all(dir);
}

TEST(ScoreSampling, TruncatedFileIsScoredOverWhatItHasAndSaysSo) {
  const fs::path dir = fresh_test_dir("score_test");
  write_file(dir / "short.csv", paper_file(6));
  const Json m = score_json(dir / "short.csv", "--set duration=0.01", dir);
  EXPECT_EQ(m["truncated"], true);
  EXPECT_EQ(m["diverged"], false);
  EXPECT_DOUBLE_EQ(m["truncated_at"].get<double>(), 0.006);
  EXPECT_EQ(m["steps"], 6);
  EXPECT_EQ(m["planned_steps"], 10);
  EXPECT_GT(m["errors"]["vs_nonlinear"]["rms"]["theta"].get<double>(), 0.0);
  const auto text =
      cli(fmt::format("score --trajectory '{}' --set duration=0.01", (dir / "short.csv").string()),
          dir);
  EXPECT_HAS(text.out,
             "truncated: ends at t = 0.006 s, before the scenario's 0.01 s (6 of 10 steps)");
  fs::remove_all(dir);
}

TEST(ScoreSampling, DivergedRowsEndTheTrajectory) {
  const fs::path dir = fresh_test_dir("score_test");
  // From row 7 on the values blow up: beyond 1e3, then inf and nan.
  const std::string text = paper_file(10, "# scenario: paper\n", [](int k, std::string& row) {
    if (k == 7) row = "0.007,2e3,0.1,5e4,1";
    if (k == 8) row = "0.008,inf,0.1,nan,1";
    if (k > 8) row = fmt::format("{},nan,nan,nan,nan", k * 1e-3);
  });
  write_file(dir / "blowup.csv", text);
  const Json m = score_json(dir / "blowup.csv", "--set duration=0.01", dir);
  EXPECT_EQ(m["diverged"], true);
  EXPECT_DOUBLE_EQ(m["diverged_at"].get<double>(), 0.007);
  EXPECT_EQ(m["steps"], 7);
  EXPECT_DOUBLE_EQ(m["simulated_seconds"].get<double>(), 0.006);
  EXPECT_EQ(m["truncated"], false);
  // The metrics are those of the rows before it.
  write_file(dir / "before.csv", paper_file(6));
  const Json b = score_json(dir / "before.csv", "--set duration=0.01", dir);
  EXPECT_EQ(m["errors"], b["errors"]);
  EXPECT_EQ(m["energy_drift"], b["energy_drift"]);
  const auto said =
      cli(fmt::format("score --trajectory '{}' --set duration=0.01", (dir / "blowup.csv").string()),
          dir);
  EXPECT_HAS(said.out, "diverged at t = 0.007 s (line 10)");
  fs::remove_all(dir);
}

// core's own scheme stepped through `s` from its initial state at t = k dt,
// measured as `run` measures an engine: the metrics a run of it would give.
// GCC 12 sees a State's small_vector move, inlined into the trajectory's
// growth, as reading past its inline buffer (it does not).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overread"
modalbench::RunResult core_run(const modalbench::Scenario& s, bool rk4, std::int64_t every = 1) {
  modalbench::RunResult r;
  r.engine = "core";
  r.variant = rk4 ? "rk4" : "semi-implicit-euler";
  r.scenario = s;
  r.dt = s.dt;
  r.planned_steps = s.steps(s.dt);
  PlanarState q = s.initial_state();
  r.trajectory.t.push_back(0.0);
  r.trajectory.q.push_back(q);
  for (std::int64_t k = 0; k < r.planned_steps; ++k) {
    r.steps = k + 1;  // a divergent step counts, as in a run
    const double t = static_cast<double>(k) * s.dt;
    q = rk4 ? modalbench::rk4_step(s.parameters, q, s.dt, t)
            : modalbench::semi_implicit_euler_step(s.parameters, q, s.dt, t);
    if (modalbench::divergent(q)) {
      r.diverged = true;
      r.diverged_at = static_cast<double>(k + 1) * s.dt;
      break;
    }
    if ((k + 1) % every == 0 || k + 1 == r.planned_steps) {
      r.trajectory.t.push_back(static_cast<double>(k + 1) * s.dt);
      r.trajectory.q.push_back(q);
    }
  }
  modalbench::measure(r,
                      every == 1 && !r.diverged ? modalbench::References::make(s, s.dt) : nullptr);
  return r;
}
#pragma GCC diagnostic pop

// The largest difference of any coordinate between a file's rows and a
// trajectory at the same times.
// Over the trajectory's times only when `rows_beyond` (a file whose last
// rows diverged).
double max_state_difference(const modalbench::score::TrajectoryFile& f,
                            const modalbench::Trajectory& tr, bool rows_beyond = false) {
  if (!rows_beyond) {
    EXPECT_EQ(f.t.size(), tr.t.size());
  }
  double worst = 0.0;
  for (std::size_t k = 0; k < std::min(f.t.size(), tr.t.size()); ++k) {
    EXPECT_EQ(f.t[k], tr.t[k]) << "row " << k;
    worst = std::max(worst, modalbench::testing::max_difference(f.q[k], tr.q[k]));
  }
  return worst;
}

// The scored file's metrics beside core's: every error within the states'
// largest difference (|rms(a - r) - rms(b - r)| <= max |a - b|), the rest
// to round-off.
void expect_same_metrics(const Json& scored, const modalbench::RunResult& core, double bound) {
  // As written: NaN becomes null.
  const Json c = Json::parse(modalbench::metrics_json(core).dump());
  for (const char* ref : {"vs_nonlinear", "vs_linear"}) {
    for (const char* stat : {"rms", "max"}) {
      for (const char* coord : modalbench::kCoordinateNames) {
        const double a = scored["errors"][ref][stat][coord].get<double>();
        const double b = c["errors"][ref][stat][coord].get<double>();
        EXPECT_LE(std::abs(a - b), bound + 1e-15 * std::abs(b))
            << ref << " " << stat << " " << coord;
      }
    }
  }
  for (const char* key : {"measured_omega_rad_s", "modal_damping", "reference_omega_rad_s"}) {
    for (std::size_t i = 0; i < 2; ++i) {
      // null (NaN) where a trajectory is too short to fit: then in both
      ASSERT_EQ(scored[key][i].is_null(), c[key][i].is_null()) << key << "[" << i << "]";
      if (c[key][i].is_null()) continue;
      const double a = scored[key][i].get<double>();
      const double b = c[key][i].get<double>();
      EXPECT_NEAR(a, b, 1e-9 * std::max(1.0, std::abs(b))) << key << "[" << i << "]";
    }
  }
  EXPECT_NEAR(scored["energy_drift"]["max_abs"].get<double>(),
              c["energy_drift"]["max_abs"].get<double>(), 1e-12);
  EXPECT_EQ(scored["steps"], c["steps"]);
  EXPECT_EQ(scored["diverged"], c["diverged"]);
}

struct ExampleCase {
  std::string scenario;
  std::string scheme;
  int every;
};

void PrintTo(const ExampleCase& c, std::ostream* os) {
  *os << c.scenario << " " << c.scheme << " every " << c.every;
}

class PythonExample : public ::testing::TestWithParam<ExampleCase> {};

// The worked example integrates the scenario in Python; scored, its metrics
// are core's own scheme's of the same kind, to round-off.
TEST_P(PythonExample, ScoresAsCoresOwnSchemeOfTheSameKind) {
  const ExampleCase& c = GetParam();
  // A folder of its own (fresh_test_dir's would nest under the test's name,
  // which has a '/', and leave its parent behind).
  const fs::path dir =
      fs::temp_directory_path() /
      fmt::format("score_test-{}-example-{}-{}-{}", ::getpid(), c.scenario, c.scheme, c.every);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "example.csv";
  const auto py = python(fmt::format("--scenario {} --scheme {} --every {} --out '{}'", c.scenario,
                                     c.scheme, c.every, file.string()),
                         dir);
  ASSERT_EQ(py.exit_code, 0) << py.err;
  const Json m = score_json(file, "", dir);
  ASSERT_TRUE(m.is_object());
  EXPECT_EQ(m["external"]["tool"], "example-python");
  EXPECT_EQ(m["external"]["variant"], c.scheme);
  EXPECT_EQ(m["external"]["sample_every"], c.every);
  EXPECT_EQ(m["truncated"], false);
  const modalbench::Scenario s = modalbench::find_scenario(c.scenario);
  const modalbench::RunResult core = core_run(s, c.scheme == "rk4", c.every);
  const double diff =
      max_state_difference(modalbench::score::read_trajectory_file(file.string()), core.trajectory);
  EXPECT_LE(diff, 1e-13) << "Python's states are not core's to round-off";
  expect_same_metrics(m, core, diff);
  std::cout << fmt::format(
      "{} {} every {}: states differ by at most {:.3g}; rms theta vs nonlinear: scored {:.6e}, "
      "core {:.6e} rad; measured omega_2 scored {:.12g}, core {:.12g} rad/s\n",
      c.scenario, c.scheme, c.every, diff,
      m["errors"]["vs_nonlinear"]["rms"]["theta"].get<double>(), core.vs_nonlinear.rms[0],
      m["measured_omega_rad_s"][1].get<double>(), core.measured.omega(1));
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Schemes, PythonExample,
                         ::testing::Values(ExampleCase{"paper", "rk4", 1},
                                           ExampleCase{"paper", "semi-implicit-euler", 1},
                                           ExampleCase{"paper", "rk4", 7},
                                           ExampleCase{"damped", "semi-implicit-euler", 10},
                                           ExampleCase{"forced", "rk4", 1}),
                         [](const auto& test) {
                           std::string name = test.param.scenario + "_" + test.param.scheme +
                                              "_every" + std::to_string(test.param.every);
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST(PythonExampleDiverges, UnstableSemiImplicitEulerOnStiffIsScoredDiverged) {
  // omega_2 dt = 47.94 x 0.05 = 2.4 > 2: semi-implicit Euler grows.
  const fs::path dir = fresh_test_dir("score_test");
  const fs::path file = dir / "stiff.csv";
  const auto py = python(fmt::format("--scenario stiff --set dt=0.05 --scheme semi-implicit-euler "
                                     "--out '{}'",
                                     file.string()),
                         dir);
  ASSERT_EQ(py.exit_code, 0) << py.err;
  const Json m = score_json(file, "", dir);
  ASSERT_TRUE(m.is_object());
  modalbench::Scenario s = modalbench::find_scenario(
      "stiff", std::vector<modalbench::Override>{{"dt", "0.05", "--set"}});
  const modalbench::RunResult core = core_run(s, false);
  ASSERT_TRUE(core.diverged);
  EXPECT_EQ(m["diverged"], true);
  EXPECT_DOUBLE_EQ(m["diverged_at"].get<double>(), core.diverged_at);
  expect_same_metrics(m, core,
                      max_state_difference(modalbench::score::read_trajectory_file(file.string()),
                                           core.trajectory, true));
  fs::remove_all(dir);
}

TEST(ScoreRunFiles, RunsOwnTrajectoryScoresAsTheRunMeasuredIt) {
  // MuJoCo's clock sums dt: its times drift from k dt by round-off, and the
  // score takes them as they are, like the run.
  const fs::path dir = fresh_test_dir("score_test");
  const auto run = cli(fmt::format("run --engine mujoco:euler --scenario paper --duration 2 "
                                   "--output-every 1 --out '{}'",
                                   (dir / "run").string()),
                       dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Json ran = Json::parse(read_text(dir / "run" / "metrics.json"));
  const Json m = score_json(dir / "run" / "trajectory.csv",
                            "--scenario paper --set duration=2 --name mujoco-copy:euler", dir);
  ASSERT_TRUE(m.is_object());
  EXPECT_EQ(m["errors"], ran["errors"]);
  EXPECT_EQ(m["energy_drift"], ran["energy_drift"]);
  EXPECT_EQ(m["measured_omega_rad_s"], ran["measured_omega_rad_s"]);
  EXPECT_EQ(m["modal_damping"], ran["modal_damping"]);
  EXPECT_EQ(m["steps"], ran["steps"]);
  fs::remove_all(dir);
}

TEST(ScoreExternalJob, ScoredIntoASweepAndShownInItsReport) {
  const fs::path dir = fresh_test_dir("score_test");
  const fs::path results = dir / "results";
  const auto sweep = cli(fmt::format("sweep --engines mujoco:euler --scenarios paper --dt 1e-3 "
                                     "--duration 2 --jobs 1 --out '{}'",
                                     results.string()),
                         dir);
  ASSERT_EQ(sweep.exit_code, 0) << sweep.err;
  const fs::path file = dir / "example.csv";
  ASSERT_EQ(python(fmt::format("--scenario paper --set duration=2 --out '{}'", file.string()), dir)
                .exit_code,
            0);
  const auto scored = cli(fmt::format("score --trajectory '{}' --set duration=2 --out '{}'",
                                      file.string(), results.string()),
                          dir);
  ASSERT_EQ(scored.exit_code, 0) << scored.err;
  const fs::path job = results / "external-example-python-rk4__paper__dt0.001";
  ASSERT_TRUE(fs::exists(job / "metrics.json")) << scored.out;
  const Json status = Json::parse(read_text(job / "status.json"));
  EXPECT_EQ(status["external"], true);
  EXPECT_EQ(status["status"], "ok");
  EXPECT_EQ(status["tool"], "example-python");
  EXPECT_EQ(status["tool_version"].get<std::string>().rfind("python-3", 0), 0u);
  // Scored again, it replaces its own folder; the sweep's jobs are never replaced.
  EXPECT_EQ(cli(fmt::format("score --trajectory '{}' --set duration=2 --out '{}'", file.string(),
                            results.string()),
                dir)
                .exit_code,
            0);
  // A file that stops early is a job of its own, truncated, and says so.
  const fs::path part = dir / "part.csv";
  ASSERT_EQ(python(fmt::format("--scenario paper --set duration=2 --steps 1500 --out '{}'",
                               part.string()),
                   dir)
                .exit_code,
            0);
  ASSERT_EQ(cli(fmt::format("score --trajectory '{}' --set duration=2 --name example-python:part "
                            "--out '{}'",
                            part.string(), results.string()),
                dir)
                .exit_code,
            0);
  EXPECT_EQ(Json::parse(read_text(results / "external-example-python-part__paper__dt0.001" /
                                  "status.json"))["status"],
            "truncated");
  const auto report =
      cli(fmt::format("report '{}' --out '{}'", results.string(), (dir / "report").string()), dir);
  ASSERT_EQ(report.exit_code, 0) << report.err;
  const std::string readme = read_text(dir / "report" / "README.md");
  const std::string engine = fmt::format("example-python (external, version {})",
                                         status["tool_version"].get<std::string>());
  EXPECT_HAS(readme, engine);
  EXPECT_HAS(readme, "example-python:rk4 (external)");
  EXPECT_HAS(readme, "mujoco:euler");
  EXPECT_HAS(readme, "example-python:part (external)");
  // Files that declare no precision: the report says it does not know it,
  // never that every variant is double.
  EXPECT_EQ(readme.find("Every variant of the sweep declares double precision"), std::string::npos);
  EXPECT_HAS(readme,
             "the results do not record the precision of example-python:part (external), "
             "example-python:rk4 (external)");
  EXPECT_HAS(readme,
             "truncated: ends at t = 1.5 s, before the scenario's 2 s (1500 of 2000 steps)");
  // The external job's errors are in the report's table beside the engine's.
  const Json m = Json::parse(read_text(job / "metrics.json"));
  EXPECT_HAS(readme,
             fmt::format("{:.3e}", m["errors"]["vs_nonlinear"]["rms"]["theta"].get<double>()));
  fs::remove_all(dir);
}

}  // namespace
