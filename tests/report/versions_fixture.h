// A results folder with two versions of one engine, for the report's
// "Versions of one engine" section and `compare --variants`, with no
// external engine: a sweep of MuJoCo's euler and rk4, each job copied under
// the engine name `mujoco3` (family mujoco in its metrics.json and the
// manifest, engine_version 3.3.8) and added to the summary, so that the
// copies are the same as the originals to every digit; perturb_theta then
// moves one copy's trajectory.
#pragma once

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support.h"

namespace modalbench::testing {

inline nlohmann::ordered_json read_json_file(const std::filesystem::path& p) {
  return nlohmann::ordered_json::parse(read_text(p));
}

inline void write_json_file(const std::filesystem::path& p, const nlohmann::ordered_json& j) {
  std::ofstream(p) << j.dump(2) << "\n";
}

/// The variants the fixture sweep runs, as `modalbench sweep --engines` takes them.
inline constexpr const char* kVersionsEngines = "mujoco:euler,mujoco:rk4";

/// Runs the fixture sweep into `folder`/plain (the log beside it), and
/// `folder`/sweep, the same with the mujoco3 copies added; false when the
/// sweep fails.
inline bool make_versions_sweep(const std::filesystem::path& folder, const std::string& cli) {
  namespace fs = std::filesystem;
  using Json = nlohmann::ordered_json;
  const fs::path sweep = folder / "sweep";
  const std::string command = fmt::format(
      "'{}' sweep --engines '{}' --scenarios paper,damped --dt 1e-2,1e-3 --duration 2 --jobs 2 "
      "--out '{}' >/dev/null 2>'{}' </dev/null",
      cli, kVersionsEngines, sweep.string(), (folder / "sweep.log").string());
  if (std::system(command.c_str()) != 0) return false;
  fs::copy(sweep, folder / "plain", fs::copy_options::recursive);
  Json summary = read_json_file(sweep / "summary.json");
  Json copies = Json::array();
  for (const Json& row : summary) {
    if (row.at("engine") != "mujoco") continue;
    const std::string from = row.at("folder").get<std::string>();
    const std::string to = "mujoco3" + from.substr(std::string("mujoco").size());
    fs::copy(sweep / from, sweep / to, fs::copy_options::recursive);
    Json m = read_json_file(sweep / to / "metrics.json");
    m["engine"] = "mujoco3";
    m["variant_info"]["engine"] = "mujoco3";
    m["variant_info"]["family"] = "mujoco";
    m["variant_info"]["engine_version"] = "3.3.8";
    m["engine_info"]["engine_version"] = "3.3.8";
    write_json_file(sweep / to / "metrics.json", m);
    Json s = read_json_file(sweep / to / "status.json");
    s["engine"] = "mujoco3:" + row.at("variant").get<std::string>();
    s["folder"] = to;
    s["identity"]["engine"] = s["engine"];
    write_json_file(sweep / to / "status.json", s);
    Json copy = row;
    copy["engine"] = "mujoco3";
    copy["folder"] = to;
    copy["engine_version"] = "3.3.8";
    copies.push_back(copy);
  }
  for (const Json& c : copies) summary.push_back(c);
  write_json_file(sweep / "summary.json", summary);
  Json manifest = read_json_file(sweep / "manifest.json");
  Json variants = manifest["variants"];
  for (const Json& v : manifest["variants"]) {
    Json copy = v;
    copy["engine"] = "mujoco3";
    copy["family"] = "mujoco";
    copy["engine_version"] = "3.3.8";
    variants.push_back(copy);
  }
  manifest["variants"] = variants;
  write_json_file(sweep / "manifest.json", manifest);
  return true;
}

/// Adds `delta` to the engine's theta (column 2) of data row `row` (from 0)
/// of `job`'s trajectory.csv, written with `digits` significant digits.
inline void perturb_theta(const std::filesystem::path& job, std::size_t row, double delta,
                          int digits = 10) {
  const std::filesystem::path file = job / "trajectory.csv";
  std::istringstream in(read_text(file));
  std::string line, out;
  for (std::size_t n = 0; std::getline(in, line); ++n) {
    if (n == row + 1) {
      const std::size_t a = line.find(',') + 1, b = line.find(',', a);
      const double theta = std::stod(line.substr(a, b - a)) + delta;
      line = line.substr(0, a) + fmt::format("{:.{}g}", theta, digits) + line.substr(b);
    }
    out += line + "\n";
  }
  std::ofstream(file) << out;
}

/// Adds one unit of the last of `digits` significant digits to the engine's
/// theta of data row `row` of `job`'s trajectory.csv: a change the file's
/// rounding could make alone.
inline void nudge_last_digit(const std::filesystem::path& job, std::size_t row, int digits = 10) {
  const std::filesystem::path file = job / "trajectory.csv";
  std::istringstream in(read_text(file));
  std::string line;
  for (std::size_t n = 0; std::getline(in, line) && n <= row; ++n) {
  }
  const std::size_t a = line.find(',') + 1;
  const double theta = std::stod(line.substr(a, line.find(',', a) - a));
  const double unit = std::pow(10.0, std::floor(std::log10(std::abs(theta))) - digits + 1);
  perturb_theta(job, row, unit, digits);
}

// The tests of a versions sweep: the sweep made once (shared by the test
// binary's suites, in the test artifacts) and a fresh folder per test. The
// binary defines MODALBENCH_CLI and MODALBENCH_TEST_ARTIFACTS.
class VersionsSweepTest : public ::testing::Test {
 protected:
  explicit VersionsSweepTest(std::string prefix) : prefix_(std::move(prefix)) {}

  static void SetUpTestSuite() {
    shared_ = std::filesystem::path(MODALBENCH_TEST_ARTIFACTS) / "versions-test-sweep";
    ok_ = shared_artifacts(
        shared_, MODALBENCH_CLI, "sweep/summary.json",
        [](const std::filesystem::path& f) { return make_versions_sweep(f, MODALBENCH_CLI); });
  }
  void SetUp() override {
    ASSERT_TRUE(ok_) << read_text(shared_ / "sweep.log");
    dir_ = fresh_test_dir(prefix_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  static inline std::filesystem::path shared_;
  static inline bool ok_ = false;
  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace modalbench::testing
