// Tests the sweep's engine options: `--engine-opt [ENGINE[:VARIANT]:]NAME=VALUE`
// and a sweep file's [engine_options] tables reach each job's engine (its
// metrics.json records them, and the settings the engine used), the command
// line overriding the file and a variant's table an engine's; an option a
// variant does not know, a value out of its range or a scope that names no
// engine is refused before any job runs; and every variant's factory checks
// the same list the sweep checks.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "engines/registry.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using modalbench::testing::read_text;
using modalbench::testing::run_command;

bool has_ode() {
  for (const auto& ev : modalbench::all_variants()) {
    if (ev.full_name() == "ode:quickstep") return true;
  }
  return false;
}

class SweepEngineOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!has_ode()) GTEST_SKIP() << "needs ODE";
    dir_ = modalbench::testing::fresh_test_dir("modalbench-sweep-options-test");
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  modalbench::testing::CommandResult sweep(const std::string& args) const {
    return run_command(
        MODALBENCH_CLI,
        fmt::format("sweep --scenarios paper --dt 1e-2 --duration 0.2 --jobs 2 {}", args), dir_);
  }

  Json metrics(const fs::path& out, const std::string& variant) const {
    std::string folder = variant;
    folder[folder.find(':')] = '-';
    return Json::parse(read_text(out / (folder + "__paper__dt0.01") / "metrics.json"));
  }

  void expect_refused(const modalbench::testing::CommandResult& r, const std::string& text,
                      const fs::path& out) const {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "a job ran";
  }

  fs::path dir_;
};

TEST_F(SweepEngineOptionsTest, AnOptionReachesEveryJobOfItsScopeAndIsRecorded) {
  const fs::path out = dir_ / "r";
  const auto r = sweep(fmt::format(
      "--engines 'ode:*' --engine-opt ode:quickstep:iterations=70 --engine-opt ode:erp=0.5 "
      "--out '{}'",
      out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json q = metrics(out, "ode:quickstep");
  EXPECT_EQ(q["engine_options"], Json({{"erp", "0.5"}, {"iterations", "70"}}));
  EXPECT_EQ(q["engine_info"]["iterations"], "70");
  EXPECT_EQ(q["engine_info"]["erp"], "0.5");
  const Json s = metrics(out, "ode:step");
  EXPECT_EQ(s["engine_options"], Json({{"erp", "0.5"}}));
  EXPECT_EQ(s["engine_info"]["erp"], "0.5");
  const Json m = Json::parse(read_text(out / "manifest.json"));
  const Json& o = m["inputs"]["engine_options"];
  EXPECT_EQ(o["by_variant"]["ode:quickstep"], Json({{"erp", "0.5"}, {"iterations", "70"}}));
  EXPECT_EQ(o["by_variant"]["ode:step"], Json({{"erp", "0.5"}}));
  ASSERT_EQ(o["given"].size(), 2u);
  EXPECT_EQ(o["given"][0], Json({{"scope", "ode:quickstep"},
                                 {"name", "iterations"},
                                 {"value", "70"},
                                 {"command_line", true}}));
  // Resuming with other options is another sweep: refused.
  const auto again = sweep(fmt::format(
      "--engines 'ode:*' --engine-opt ode:quickstep:iterations=71 --engine-opt ode:erp=0.5 "
      "--resume --out '{}'",
      out.string()));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("holds another sweep's results"), std::string::npos) << again.err;
}

TEST_F(SweepEngineOptionsTest, TheFilesTablesApplyNarrowestFirstAndTheCommandLineWins) {
  const fs::path file = dir_ / "sweep.toml";
  std::ofstream(file) << "engines = [\"ode:*\"]\nscenarios = [\"paper\"]\ndt = [1e-2]\n"
                         "[engine_options.ode]\nerp = 0.4\niterations = 30\n"
                         "[engine_options.\"ode:quickstep\"]\nerp = 0.6\n"
                         "[engine_options.\"ode:step\"]\niterations = 1\n";
  // ode's table gives iterations to ode:step too, which has none: refused,
  // naming the table and the variant.
  expect_refused(
      sweep(fmt::format("--config '{}' --out '{}'", file.string(), (dir_ / "refused").string())),
      "engine_options.\"ode\".iterations = 30: ode:step has no option 'iterations'",
      dir_ / "refused");
  std::ofstream(file) << "engines = [\"ode:*\"]\nscenarios = [\"paper\"]\ndt = [1e-2]\n"
                         "[engine_options.ode]\nerp = 0.4\n"
                         "[engine_options.\"ode:quickstep\"]\nerp = 0.6\niterations = 30\n";
  const fs::path out = dir_ / "r";
  const auto r =
      sweep(fmt::format("--config '{}' --engine-opt ode:quickstep:iterations=40 "
                        "--out '{}'",
                        file.string(), out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(metrics(out, "ode:step")["engine_info"]["erp"], "0.4");
  EXPECT_EQ(metrics(out, "ode:quickstep")["engine_info"]["erp"], "0.6");
  EXPECT_EQ(metrics(out, "ode:quickstep")["engine_info"]["iterations"], "40");
}

TEST_F(SweepEngineOptionsTest, WhatAVariantDoesNotTakeIsRefusedBeforeAnyJobRuns) {
  const fs::path out = dir_ / "r";
  const std::string o = fmt::format("--out '{}'", out.string());
  expect_refused(sweep("--engines ode:step --engine-opt iterations=100 " + o),
                 "--engine-opt iterations=100: ode:step has no option 'iterations' (options: "
                 "erp, cfm)",
                 out);
  // An unscoped option applies to every variant of the sweep: one that does
  // not take it is named, with how to give it to the other.
  expect_refused(sweep("--engines 'ode:*' --engine-opt iterations=100 " + o),
                 "ode:step has no option 'iterations'", out);
  expect_refused(sweep("--engines 'ode:*' --engine-opt iterations=100 " + o),
                 "ode:quickstep:iterations=100", out);
  expect_refused(sweep("--engines ode:quickstep --engine-opt iterations=0 " + o),
                 "--engine-opt iterations=0: ode:quickstep takes a whole number in [1, 1000000] "
                 "for iterations",
                 out);
  expect_refused(sweep("--engines ode:quickstep --engine-opt iterations=2.5 " + o),
                 "takes a whole number", out);
  expect_refused(sweep("--engines ode:quickstep --engine-opt erp=abc " + o),
                 "ode:quickstep takes a number in [0, 1] for erp", out);
  expect_refused(sweep("--engines ode:quickstep --engine-opt odd:iterations=1 " + o),
                 "'odd' is no engine or engine:variant; did you mean 'ode'?", out);
  expect_refused(sweep("--engines ode:quickstep --engine-opt =1 " + o),
                 "expected [ENGINE[:VARIANT]:]NAME=VALUE", out);
  expect_refused(sweep("--engines ode:quickstep --engine-opt iterations " + o),
                 "expected [ENGINE[:VARIANT]:]NAME=VALUE", out);
  // A variant outside the sweep is still checked against what it takes.
  expect_refused(sweep("--engines ode:quickstep --engine-opt ode:step:iterations=5 " + o),
                 "ode:step has no option 'iterations'", out);
  const fs::path file = dir_ / "bad.toml";
  std::ofstream(file) << "engines = [\"ode:step\"]\nscenarios = [\"paper\"]\ndt = [1e-2]\n"
                         "[engine_options.ode]\nerp = true\n";
  expect_refused(sweep(fmt::format("--config '{}' {}", file.string(), o)),
                 "engine_options.\"ode\".erp = true: must be a number or a string", out);
  std::ofstream(file) << "engines = [\"ode:step\"]\nscenarios = [\"paper\"]\ndt = [1e-2]\n"
                         "engine_options = 3\n";
  expect_refused(sweep(fmt::format("--config '{}' {}", file.string(), o)),
                 "engine_options = 3: must be a table", out);
}

// The sweep checks a variant's options from Variant::options without
// building anything; its factory must check the same list, or the sweep
// would pass what every job then refuses (or refuse what they take).
TEST(EngineOptionLists, EveryFactoryTakesWhatItsVariantListsAndNothingElse) {
  for (const auto& ev : modalbench::all_variants()) {
    const modalbench::Scenario s = modalbench::find_scenario("paper");
    auto build = [&](const modalbench::EngineOptions& options) {
      return ev.engine->build(s, *ev.variant, s.dt, options);
    };
    EXPECT_THROW(build({{"no_such_option", "1"}}), modalbench::InputError) << ev.full_name();
    for (const modalbench::OptionSpec& o : ev.variant->options) {
      const std::string name(o.name);
      for (double v : {o.min, o.max}) {
        const std::string text = fmt::format("{}", v);
        EXPECT_NO_THROW(build({{name, text}})) << ev.full_name() << " " << name << "=" << text;
        EXPECT_EQ(
            modalbench::engine_option_problem(ev.full_name(), name, text, ev.variant->options), "");
      }
      // Beyond the largest by more than its rounding (a range may end at 1e30).
      const std::string beyond = fmt::format("{}", o.max + std::max(1.0, 1e-6 * o.max));
      EXPECT_THROW(build({{name, beyond}}), modalbench::InputError)
          << ev.full_name() << " " << name << "=" << beyond;
      EXPECT_NE(
          modalbench::engine_option_problem(ev.full_name(), name, beyond, ev.variant->options), "");
    }
  }
}

}  // namespace
