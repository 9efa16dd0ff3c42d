// frf.json and stability.json as records: each written and read back
// unchanged, a file without the fields older versions lack still read (those
// unknown), and every kind of damage named by file and field.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "bench/records/frf.h"
#include "bench/records/stability.h"
#include "core/error.h"
#include "tests/records/support.h"

namespace modalbench {
namespace {

namespace fs = std::filesystem;

using modalbench::testing::error_of;

fs::path temp_file(const std::string& name, const std::string& text) {
  return modalbench::testing::temp_file("modalbench-frf-stability-test", name, text);
}

FrfRecord frf() {
  FrfRecord f;
  f.engine = "ode";
  f.variant = "step";
  f.scenario = "forced";
  f.scenario_source = "built-in";
  f.dt = 1e-3;
  f.parameters.c_x = 1.0;
  f.parameters.F0 = 0.05;
  f.initial.theta0_deg = 0.0;
  f.grid_source = "--omega";
  f.grid = {3.0, 3.3};
  f.slowest_decay_time = 12.5;
  f.settle_rule = "max(5 slowest decay times, 10 forcing periods)";
  f.fit_rule = "whole periods";
  f.initial_state_rule = "the exact linear steady state at t = 0";
  f.points = {{3.0, "ok", "", 60.0, 12, 25.1, 85000},
              {3.3, "crashed", "Segmentation fault", 60.0, 13, 24.7, 0}};
  f.peak_of = "|theta| / F0 (rad/N)";
  for (int m = 1; m <= 2; ++m) {
    FrfModePeaks p;
    p.mode = m;
    p.omega_rad_s = 3.3 * m;
    p.natural_omega_rad_s = 3.31 * m;
    p.damped_omega_rad_s = 3.29 * m;
    p.zeta = 0.01;
    p.exact = {true, 3.3 * m, 2.5};
    p.engine = {true, 3.301 * m, 2.49};
    p.exact_sampled = {true, 3.3002 * m, 2.499};
    p.engine_shift = 3e-4;
    p.engine_height_error = -4e-3;
    p.grid_shift = 6e-5;
    p.grid_height_error = -4e-4;
    f.peaks.push_back(p);  // the reference's peak not found: its errors unknown
  }
  return f;
}

StabilityTrial trial(double dt, const std::string& outcome) {
  StabilityTrial t;
  t.dt = dt;
  t.outcome = outcome;
  t.steps = 1000;
  t.spectral_radius = 1.0;
  t.run_growth = outcome == "growing" ? 1.5 : 1.0;
  t.envelope_ratio = 0.99;
  return t;
}

StabilityRecord stability() {
  StabilityRecord s;
  s.scenario = "paper";
  s.duration = 10.0;
  s.dt = 1e-3;
  s.omega_2 = 6.010035;
  s.growth_limit = 1.0001;
  s.amplitude_scale = 1e-3;
  StabilityVariant euler;
  euler.variant = "mujoco:euler";
  euler.search = {"found", "", 0.332, 0.335, {trial(0.1, "stable"), trial(0.4, "growing")}};
  euler.omega_dt_max = 1.995;
  euler.theory = 2.0;
  euler.theory_formula = "2 / omega_2";
  euler.ratio = 0.9976;
  euler.wall_seconds = 1.5;
  StabilityVariant crashed;
  crashed.variant = "mujoco:rk4";
  StabilityTrial segv = trial(0.01, "crashed");
  segv.spectral_radius = segv.run_growth = segv.envelope_ratio = std::nan("");
  segv.message = "Segmentation fault";
  crashed.search = {"unstable_everywhere", "", std::nullopt, 0.01, {segv}};
  crashed.wall_seconds = 0.2;
  s.variants = {euler, crashed};
  return s;
}

TEST(FrfRecord, WrittenAndReadBackUnchanged) {
  const FrfRecord f = frf();
  const Json j = to_json(f);
  EXPECT_TRUE(j["parameters"]["Omega"].is_null());  // each point has its own
  EXPECT_TRUE(j["peaks"][0]["reference_shift"].is_null());
  const FrfRecord back = frf_from_json(j, "frf.json");
  EXPECT_EQ(to_json(back).dump(2), j.dump(2));
  EXPECT_EQ(back.full_name(), "ode:step");
  EXPECT_EQ(back.parameters.F0, 0.05);
  EXPECT_EQ(back.points[1].status, "crashed");
  EXPECT_EQ(back.points[0].steps, 85000);
  EXPECT_TRUE(back.peaks[1].engine.found);
  EXPECT_FALSE(back.peaks[1].reference.found);
  EXPECT_TRUE(std::isnan(back.peaks[1].reference.omega));
  EXPECT_EQ(back.peaks[1].engine_shift, 3e-4);

  const fs::path file = temp_file("frf.json", j.dump(2));
  EXPECT_EQ(to_json(read_frf_record(file.string())).dump(2), j.dump(2));
}

// A file written before the modes' frequencies were named as `analyze`
// names them, and without its damping and forcing named: those unknown.
TEST(FrfRecord, AnOlderFileLeavesWhatItLacksUnknown) {
  Json j = to_json(frf());
  for (Json& p : j["peaks"]) {
    p.erase("omega_rad_s");
    p.erase("natural_omega_rad_s");
    p["damped_omega"] = p["damped_omega_rad_s"];  // |lambda| under another name
    p.erase("damped_omega_rad_s");
  }
  for (const char* key : {"c_theta", "c_x", "F0", "T0", "Omega"}) j["parameters"].erase(key);
  j.erase("scenario_source");
  const FrfRecord f = frf_from_json(j, "old/frf.json");
  EXPECT_TRUE(std::isnan(f.peaks[0].omega_rad_s));
  EXPECT_TRUE(std::isnan(f.peaks[0].natural_omega_rad_s));
  EXPECT_TRUE(std::isnan(f.peaks[0].damped_omega_rad_s));  // not taken from damped_omega
  EXPECT_TRUE(std::isnan(f.parameters.F0));
  EXPECT_TRUE(std::isnan(f.parameters.c_x));
  EXPECT_EQ(f.scenario_source, "");
  EXPECT_EQ(f.peaks[0].exact.omega, 3.3);
}

TEST(FrfRecord, DamageIsNamed) {
  const Json good = to_json(frf());
  auto damaged = [&](const std::function<void(Json&)>& damage) {
    Json j = good;
    damage(j);
    return error_of([&] { frf_from_json(j, "r/frf.json"); });
  };
  EXPECT_EQ(damaged([](Json& j) { j.erase("engine"); }), "r/frf.json: engine is missing");
  EXPECT_EQ(damaged([](Json& j) { j["engine"] = ""; }),
            "r/frf.json: engine holds \"\": must be an engine's name");
  EXPECT_EQ(damaged([](Json& j) { j["dt"] = -1; }),
            "r/frf.json: dt holds -1: must be a positive number");
  EXPECT_EQ(damaged([](Json& j) { j["parameters"]["m1"] = "4"; }),
            "r/frf.json: parameters.m1 holds \"4\": must be a number");
  EXPECT_EQ(damaged([](Json& j) { j["parameters"]["Omega"] = "x"; }),
            "r/frf.json: parameters.Omega holds \"x\": must be a number or null");
  EXPECT_EQ(damaged([](Json& j) { j["grid"]["source"] = "file"; }),
            "r/frf.json: grid.source holds \"file\": must be \"default\" or \"--omega\"");
  EXPECT_EQ(damaged([](Json& j) { j["grid"]["omega"] = Json::array(); }),
            "r/frf.json: grid.omega holds []: must be a non-empty list of positive numbers");
  EXPECT_EQ(damaged([](Json& j) { j["points"][1]["status"] = "lost"; }),
            "r/frf.json: points[1].status holds \"lost\": must be one of ok, diverged, crashed, "
            "timed_out, failed");
  EXPECT_EQ(damaged([](Json& j) { j["points"][0]["steps"] = 1.5; }),
            "r/frf.json: points[0].steps holds 1.5: must be a whole number from 0 to 25000000");
  EXPECT_EQ(damaged([](Json& j) { j["points"].erase(1); }),
            "r/frf.json: points holds [{\"omega\":3.0,\"status\":\"ok\",\"message\"...: must be a "
            "list of one point per frequency of grid.omega (2)");
  EXPECT_EQ(damaged([](Json& j) { j["peaks"] = Json::object(); }),
            "r/frf.json: peaks holds {}: must be a list");
  EXPECT_EQ(damaged([](Json& j) { j["peaks"][1]["mode"] = 1; }),
            "r/frf.json: peaks[1].mode holds 1: must be 2, the mode of its place in the list");
  EXPECT_EQ(damaged([](Json& j) { j["peaks"][0]["exact"].erase("found"); }),
            "r/frf.json: peaks[0].exact.found is missing");
  EXPECT_EQ(damaged([](Json& j) { j["peaks"][0]["engine_shift"] = true; }),
            "r/frf.json: peaks[0].engine_shift holds true: must be a number or null");
  EXPECT_EQ(damaged([](Json& j) { j["peaks"][0].erase("zeta"); }),
            "r/frf.json: peaks[0].zeta is missing");

  EXPECT_EQ(error_of([] { read_frf_record("/nonexistent/frf.json"); }),
            "/nonexistent/frf.json: cannot read (No such file or directory)");
  const fs::path cut = temp_file("cut-frf.json", good.dump(2).substr(0, 40));
  EXPECT_EQ(
      error_of([&] { read_frf_record(cut.string()); }).rfind(cut.string() + ": is not JSON", 0),
      0u);
}

TEST(StabilityRecord, WrittenAndReadBackUnchanged) {
  const StabilityRecord s = stability();
  const Json j = to_json(s);
  EXPECT_TRUE(j["zeta_2"].is_null());
  EXPECT_EQ(j["variants"][0]["trials"], 2);
  EXPECT_TRUE(j["variants"][1]["dt_max"].is_null());
  EXPECT_TRUE(j["variants"][1]["trial_log"][0]["run_growth"].is_null());
  const StabilityRecord back = stability_from_json(j, "stability.json");
  EXPECT_EQ(to_json(back).dump(2), j.dump(2));
  EXPECT_EQ(back.variants[0].search.dt_max, 0.332);
  EXPECT_EQ(back.variants[0].theory, 2.0);
  EXPECT_EQ(back.variants[0].search.trials[1].outcome, "growing");
  EXPECT_FALSE(back.variants[1].search.dt_max);
  EXPECT_FALSE(back.variants[1].theory);
  EXPECT_TRUE(std::isnan(back.variants[1].search.trials[0].spectral_radius));

  const fs::path file = temp_file("stability.json", j.dump(2));
  EXPECT_EQ(to_json(read_stability_record(file.string())).dump(2), j.dump(2));
}

// What the search's processes send their parents through pipes.
TEST(StabilityRecord, TheProcessesRepliesReadBack) {
  const StabilitySearch search = stability().variants[0].search;
  const StabilitySearch back = search_from_json(to_json(search), "the search's result");
  EXPECT_EQ(to_json(back), to_json(search));
  EXPECT_EQ(back.trials.size(), 2u);

  TrialReply t;
  t.trial = trial(0.1, "stable");
  EXPECT_EQ(to_json(*trial_reply_from_json(to_json(t), "r").trial), to_json(*t.trial));
  TrialReply refused;
  refused.refused = "mujoco refuses scenario paper: no";
  const TrialReply r = trial_reply_from_json(to_json(refused), "r");
  EXPECT_EQ(r.refused, refused.refused);
  EXPECT_FALSE(r.trial);
  TrialReply failed;
  failed.failed = "error: out of memory";
  const TrialReply f = trial_reply_from_json(to_json(failed), "r");
  EXPECT_EQ(f.failed, failed.failed);
  EXPECT_FALSE(f.trial || f.refused);
  EXPECT_EQ(error_of([] { trial_reply_from_json(Json::array(), "the trial's result"); }),
            "the trial's result: the file holds []: must be an object");
  EXPECT_EQ(error_of([] {
              trial_reply_from_json(Json{{"dt", 0.1}, {"outcome", "stable"}}, "the trial's result");
            }),
            "the trial's result: steps is missing");
}

// Nullable numbers may be absent as well as null: unknown either way.
TEST(StabilityRecord, AbsentNullableFieldsAreUnknown) {
  Json j = to_json(stability());
  j.erase("zeta_2");
  for (const char* key :
       {"dt_max", "dt_unstable", "omega_dt_max", "theory", "ratio", "theory_formula"}) {
    j["variants"][0].erase(key);
  }
  j["variants"][0]["trial_log"][0].erase("envelope_ratio");
  const StabilityRecord s = stability_from_json(j, "s.json");
  EXPECT_TRUE(std::isnan(s.zeta_2));
  const StabilityVariant& v = s.variants[0];
  EXPECT_FALSE(v.search.dt_max || v.search.dt_unstable || v.omega_dt_max || v.theory || v.ratio);
  EXPECT_EQ(v.theory_formula, "");
  EXPECT_TRUE(std::isnan(v.search.trials[0].envelope_ratio));
  EXPECT_EQ(v.search.trials[0].spectral_radius, 1.0);
}

TEST(StabilityRecord, DamageIsNamed) {
  const Json good = to_json(stability());
  auto damaged = [&](const std::function<void(Json&)>& damage) {
    Json j = good;
    damage(j);
    return error_of([&] { stability_from_json(j, "s/stability.json"); });
  };
  EXPECT_EQ(damaged([](Json& j) { j.erase("variants"); }), "s/stability.json: variants is missing");
  EXPECT_EQ(damaged([](Json& j) { j["scenario"] = 3; }),
            "s/stability.json: scenario holds 3: must be text");
  EXPECT_EQ(damaged([](Json& j) { j["omega_2"] = 0; }),
            "s/stability.json: omega_2 holds 0: must be a positive number");
  EXPECT_EQ(damaged([](Json& j) { j["zeta_2"] = "none"; }),
            "s/stability.json: zeta_2 holds \"none\": must be a number or null");
  EXPECT_EQ(damaged([](Json& j) { j["variants"] = Json::object(); }),
            "s/stability.json: variants holds {}: must be a list");
  EXPECT_EQ(damaged([](Json& j) { j["variants"][1]["variant"] = "rk4"; }),
            "s/stability.json: variants[1].variant holds \"rk4\": must be engine:variant");
  EXPECT_EQ(damaged([](Json& j) { j["variants"][0]["status"] = "ok"; }),
            "s/stability.json: variants[0].status holds \"ok\": must be one of found, "
            "stable_at_cap, unstable_everywhere, refused, failed, undecided");
  EXPECT_EQ(damaged([](Json& j) { j["variants"][0]["dt_max"] = -0.3; }),
            "s/stability.json: variants[0].dt_max holds -0.3: must be a number >= 0 or null");
  EXPECT_EQ(damaged([](Json& j) { j["variants"][0]["theory"] = "2"; }),
            "s/stability.json: variants[0].theory holds \"2\": must be a number or null");
  EXPECT_EQ(damaged([](Json& j) { j["variants"][0]["trials"] = 3; }),
            "s/stability.json: variants[0].trials holds 3: must be the number of trial_log's "
            "entries, 2");
  EXPECT_EQ(damaged([](Json& j) { j["variants"][0].erase("wall_seconds"); }),
            "s/stability.json: variants[0].wall_seconds is missing");
  EXPECT_EQ(damaged([](Json& j) { j["variants"][0]["trial_log"][1]["outcome"] = "exploded"; }),
            "s/stability.json: variants[0].trial_log[1].outcome holds \"exploded\": must be one "
            "of stable, growing, diverged, crashed, failed, undecided");
  EXPECT_EQ(damaged([](Json& j) { j["variants"][0]["trial_log"][0]["dt"] = 0; }),
            "s/stability.json: variants[0].trial_log[0].dt holds 0: must be a positive number");
  EXPECT_EQ(damaged([](Json& j) { j["variants"][0]["trial_log"][0]["steps"] = -1; }),
            "s/stability.json: variants[0].trial_log[0].steps holds -1: must be a whole number "
            "from 0 to 9223372036854775807");
  EXPECT_EQ(damaged([](Json& j) { j["variants"][0]["trial_log"][0].erase("message"); }),
            "s/stability.json: variants[0].trial_log[0].message is missing");

  EXPECT_EQ(error_of([] { read_stability_record("/nonexistent/stability.json"); }),
            "/nonexistent/stability.json: cannot read (No such file or directory)");
}

}  // namespace
}  // namespace modalbench
