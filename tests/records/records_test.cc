// The records (bench/records): each written and read back unchanged, files
// written before a field existed still read (the field unknown), and every
// kind of damage named by file and field.
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "bench/records/metrics.h"
#include "bench/records/status.h"
#include "bench/records/summary.h"
#include "bench/records/variant_info.h"
#include "core/error.h"
#include "tests/records/support.h"

namespace modalbench {
namespace {

namespace fs = std::filesystem;

using modalbench::testing::error_of;

fs::path temp_file(const std::string& name, const std::string& text) {
  return modalbench::testing::temp_file("modalbench-records-test", name, text);
}

VariantInfo rk4() {
  VariantInfo v;
  v.engine = "mujoco";
  v.variant = "rk4";
  v.engine_version = "2.2.2";
  v.precision = "double";
  v.scheme = "explicit-runge-kutta";
  v.nominal_order = 4;
  v.accuracy = 0.0;
  v.unconverged_solver = false;
  v.options = {{"iterations", 1, 1000, true}};
  v.description = "classical Runge-Kutta";
  return v;
}

JobMetrics metrics() {
  JobMetrics m;
  m.engine = "mujoco";
  m.variant = "rk4";
  m.scenario = "paper";
  m.scenario_source = "built-in";
  m.dt = 1e-3;
  m.duration = 10.0;
  m.simulated_seconds = 10.0;
  m.steps = m.planned_steps = 10000;
  m.wall_seconds = 0.02;
  m.ns_per_step = 2000.0;
  m.vs_nonlinear.rms = {1e-9, 2e-9, 3e-9, 4e-9};
  m.vs_nonlinear.peak = {0.087, 0.02, 0.3, 0.06};
  m.energy = {1e-12, 2e-12};
  m.measured_omega = {3.3, 6.0};
  m.reference_omega = {3.3, 6.0};
  m.modal_damping = {std::numeric_limits<double>::quiet_NaN(), -1e-7};
  m.engine_info = {{"engine_version", "2.2.2"}, {"integrator", "mjINT_RK4"}};
  m.engine_options = {{"iterations", "10"}};
  m.dynamics_evaluations = JobMetrics::Evaluations{40000.0, 4.0, "mj_forward"};
  m.variant_info = rk4();
  return m;
}

TEST(RecordsTest, VariantInfoReadsBackWhatItWrote) {
  const Json j = to_json(rk4());
  const VariantInfo back = read_variant_info(JsonField(j, "x"));
  EXPECT_EQ(to_json(back), j);
  EXPECT_EQ(back.accuracy_controlled(), false);
}

TEST(RecordsTest, UnknownVariantFieldsStayUnknown) {
  const Json j = {{"engine", "tool"}, {"variant", "v"}, {"engine_version", "1.0"}};
  const VariantInfo v = read_variant_info(JsonField(j, "x"));
  EXPECT_EQ(v.precision, "");
  EXPECT_FALSE(v.nominal_order.has_value());
  EXPECT_FALSE(v.accuracy_controlled().has_value());
  EXPECT_EQ(to_json(v)["precision"], nullptr);
}

// A family is written only when the variant has one, so that results of
// engines that are no version of another (and older results) read the same.
TEST(RecordsTest, AFamilyIsWrittenOnlyWhenThereIsOne) {
  EXPECT_FALSE(to_json(rk4()).contains("family"));
  EXPECT_EQ(read_variant_info(JsonField(to_json(rk4()), "x")).family, "");
  EXPECT_EQ(rk4().family_name(), "mujoco");
  VariantInfo v = rk4();
  v.engine = "mujoco3";
  v.family = "mujoco";
  const Json j = to_json(v);
  EXPECT_EQ(j["family"], "mujoco");
  const VariantInfo back = read_variant_info(JsonField(j, "x"));
  EXPECT_EQ(back.family, "mujoco");
  EXPECT_EQ(back.family_name(), "mujoco");
  EXPECT_EQ(to_json(back), j);
}

TEST(RecordsTest, APrecisionThatIsNeitherDoubleNorFloatIsNamed) {
  const Json j = {{"engine", "e"}, {"variant", "v"}, {"precision", "double (dDOUBLE)"}};
  EXPECT_EQ(error_of([&] { read_variant_info(JsonField(j, "m.json")); }),
            "m.json: precision holds \"double (dDOUBLE)\": must be \"double\" or \"float\"");
}

TEST(RecordsTest, MetricsReadBackWhatTheyWrote) {
  const Json j = to_json(metrics());
  const JobMetrics back = metrics_from_json(j, "metrics.json");
  EXPECT_EQ(to_json(back).dump(), j.dump());  // NaN as null both ways
  EXPECT_TRUE(std::isnan(back.modal_damping[0]));
  EXPECT_EQ(back.info("integrator"), "mjINT_RK4");
}

TEST(RecordsTest, MetricsWithoutTheVariantRecordStillRead) {
  Json j = to_json(metrics());
  j.erase("variant_info");
  j.erase("damping_ratio");
  j["parameters"].erase("c_theta");
  const JobMetrics back = metrics_from_json(j, "metrics.json");
  EXPECT_FALSE(back.variant_info.has_value());
  EXPECT_TRUE(std::isnan(back.damping_ratio[0]));
  EXPECT_EQ(back.parameters.c_theta, 0.0);
}

TEST(RecordsTest, DamagedMetricsAreNamedByFileAndField) {
  Json j = to_json(metrics());
  j["errors"]["vs_nonlinear"]["rms"]["theta"] = "small";
  EXPECT_EQ(error_of([&] { metrics_from_json(j, "job/metrics.json"); }),
            "job/metrics.json: errors.vs_nonlinear.rms.theta holds \"small\": must be a number or "
            "null");
  j = to_json(metrics());
  j["parameters"].erase("m1");
  EXPECT_EQ(error_of([&] { metrics_from_json(j, "job/metrics.json"); }),
            "job/metrics.json: parameters.m1 is missing");
  j = to_json(metrics());
  j["steps"] = -1;
  EXPECT_NE(error_of([&] { metrics_from_json(j, "m"); }).find("steps holds -1"), std::string::npos);
  const fs::path cut = temp_file("cut.json", to_json(metrics()).dump().substr(0, 100));
  EXPECT_NE(error_of([&] { read_metrics(cut.string()); }).find(cut.string() + ": is not JSON"),
            std::string::npos);
  EXPECT_EQ(error_of([&] { read_metrics("/nonexistent/metrics.json"); }),
            "/nonexistent/metrics.json: cannot read (No such file or directory)");
}

TEST(RecordsTest, StatusReadsBackAndRefusesAnUnknownStatus) {
  JobStatus s;
  s.engine = "ode:step";
  s.scenario = "paper";
  s.dt = 1e-3;
  s.folder = "ode-step__paper__dt0.001";
  s.wall_seconds = 1.5;
  s.signal = "Segmentation fault";
  s.status = "crashed";
  s.message = "the last line";
  const fs::path p = temp_file("status.json", to_json(s).dump());
  EXPECT_EQ(to_json(read_status(p.string())), to_json(s));
  Json bad = to_json(s);
  bad["status"] = "fine";
  const fs::path q = temp_file("bad-status.json", bad.dump());
  EXPECT_NE(
      error_of([&] { read_status(q.string()); }).find("status holds \"fine\": must be one of ok"),
      std::string::npos);
}

TEST(RecordsTest, SummaryRowsReadBackAndAFolderOutsideIsRefused) {
  SummaryRow ran;
  ran.engine = "mujoco";
  ran.variant = "rk4";
  ran.scenario = "paper";
  ran.dt = 1e-3;
  ran.folder = "mujoco-rk4__paper__dt0.001";
  ran.status = "ok";
  ran.measured = summary_fields(metrics());
  SummaryRow not_run = ran;
  not_run.status = "not_run";
  not_run.measured.reset();
  const Json rows = to_json(std::vector<SummaryRow>{ran, not_run});
  EXPECT_EQ(to_json(summary_from_json(rows, "summary.json")), rows);
  EXPECT_EQ(rows[0]["rms_theta_vs_nonlinear"], 1e-9);
  EXPECT_FALSE(rows[1].contains("steps"));

  Json bad = rows;
  bad[1]["folder"] = "..";
  EXPECT_EQ(error_of([&] { summary_from_json(bad, "summary.json"); }),
            "summary.json: [1].folder holds \"..\": must be the name of a folder inside the "
            "results folder");
  bad = rows;
  bad[0]["dt"] = 0;
  EXPECT_EQ(error_of([&] { summary_from_json(bad, "summary.json"); }),
            "summary.json: [0].dt holds 0: must be a positive number");
}

}  // namespace
}  // namespace modalbench
