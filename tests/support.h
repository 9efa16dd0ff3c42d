// Helpers the test suites share.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/model.h"
#include "engines/engine.h"
#include "scenarios/scenario.h"

namespace modalbench::testing {

inline constexpr double kDeg = std::numbers::pi / 180.0;

/// The paper's parameters with the `paper` scenario's 1 cm bob.
inline Parameters paper_with_bob() {
  Parameters p;
  p.bob_radius = 0.01;
  return p;
}

/// Steps `sim` and `step(parameters, state, dt, t)` side by side through the
/// scenario from its initial state (t the step's start on the engine's own clock); returns the
/// largest |theta| difference.
template <typename Step>
double max_theta_difference(Simulation& sim, const Scenario& s, Step step) {
  PlanarState q = s.initial_state();
  double worst = 0.0;
  for (std::int64_t i = 0; i < s.steps(s.dt); ++i) {
    const double t = sim.time();  // the engine's clock: a forcing is seen at its time
    sim.step();
    q = step(s.parameters, q, s.dt, t);
    worst = std::max(worst, std::abs(sim.state().theta() - q.theta));
  }
  return worst;
}

/// The largest |theta| differences of `sim` from two core schemes stepped
/// beside it through the scenario from its initial state.
struct ThetaDifferences {
  double first = 0.0;
  double second = 0.0;
};

/// Steps `sim`, `first(parameters, state, dt, t)` and `second(...)` side by
/// side through the scenario from its initial state (t the step's start on
/// the engine's own clock, which drifts from k dt by round-off where the
/// engine sums dt); returns the largest |theta| difference of `sim` from each.
template <typename First, typename Second>
ThetaDifferences max_theta_differences(Simulation& sim, const Scenario& s, First first,
                                       Second second) {
  PlanarState a = s.initial_state();
  PlanarState b = a;
  ThetaDifferences worst;
  for (std::int64_t i = 0; i < s.steps(s.dt); ++i) {
    const double t = sim.time();  // the engine's clock: a forcing is seen at its time
    sim.step();
    a = first(s.parameters, a, s.dt, t);
    b = second(s.parameters, b, s.dt, t);
    const double theta = sim.state().theta();
    worst.first = std::max(worst.first, std::abs(theta - a.theta));
    worst.second = std::max(worst.second, std::abs(theta - b.theta));
  }
  return worst;
}

/// The largest difference of any coordinate of two states.
inline double max_difference(const PlanarState& a, const PlanarState& b) {
  return std::max({std::abs(a.theta - b.theta), std::abs(a.x - b.x),
                   std::abs(a.thetadot - b.thetadot), std::abs(a.xdot - b.xdot)});
}

/// Steps `sim` `n` times from a moving state (both dampers act); at each
/// step compares the engine's new state with `step` (a core scheme) taken
/// from the engine's own state before it, at the engine's time. Returns the
/// largest difference of any coordinate.
template <typename Step>
double one_step_difference(Simulation& sim, const Parameters& p, double dt, int n, Step step) {
  sim.set_state({0.1, 0.02, 0.5, -0.3});
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const PlanarState before = sim.state();
    const double t = sim.time();
    sim.step();
    worst = std::max(worst, max_difference(sim.state(), step(p, before, dt, t)));
  }
  return worst;
}

/// The value of `key` in an adapter's info, or "<missing>".
inline std::string info_value(const EngineInfo& info, const std::string& key) {
  for (const auto& [k, v] : info) {
    if (k == key) return v;
  }
  return "<missing>";
}

/// The engine statistic `key` of `sim`, or NaN when it reports none.
inline double statistic(const Simulation& sim, const std::string& key) {
  for (const auto& [k, v] : sim.statistics()) {
    if (k == key) return v;
  }
  return std::nan("");
}

/// The whole text of a file ("" if it cannot be read).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// A fresh, empty folder for the running GoogleTest test:
/// <tmp>/<prefix>-<pid>-<test name>. The caller removes it.
inline std::filesystem::path fresh_test_dir(const std::string& prefix) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      fmt::format("{}-{}-{}", prefix, ::getpid(),
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// What a command printed, and its exit code (-1 if it did not exit).
struct CommandResult {
  int exit_code;
  std::string out;
  std::string err;
};

/// Runs `program args` through the shell with stdout and stderr captured in
/// files in `dir`, and stdin empty.
inline CommandResult run_command(const std::string& program, const std::string& args,
                                 const std::filesystem::path& dir) {
  const std::filesystem::path out = dir / "stdout";
  const std::filesystem::path err = dir / "stderr";
  const std::string command =
      fmt::format("'{}' {} >'{}' 2>'{}' </dev/null", program, args, out.string(), err.string());
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(out), read_text(err)};
}

/// A command's bad-input failure: exit 2, nothing on stdout, one line on
/// stderr that contains `fragment`.
inline void expect_one_line_error(const CommandResult& r, const std::string& fragment) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
}

/// The edges of the scenario limits (scenarios/scenario.h), each with what it
/// needs beside it to be valid on `paper` (a <= L, bob_radius < L, Omega
/// when forced, a duration the reference's work allows): every value at its
/// limit is accepted. The scenario suite checks that each is; the CLI suite
/// steps every variant at each.
inline std::vector<std::vector<Override>> parameter_edges() {
  return {
      {{"m1", "1e-3"}},
      {{"m1", "1e4"}},
      {{"m2", "1e-3"}},
      {{"m2", "1e4"}},
      {{"k", "0"}},
      {{"k", "1e6"}, {"duration", "1"}},
      {{"L", "1e-3"}, {"a", "1e-3"}, {"bob_radius", "1e-4"}, {"duration", "1"}},
      {{"L", "100"}},
      {{"L", "100"}, {"a", "100"}, {"bob_radius", "99.99"}},
      {{"a", "1e-3"}},
      {{"a", "0.4"}},
      {{"g", "0"}},
      {{"g", "1e3"}},
      {{"bob_radius", "0"}},
      {{"bob_radius", "1e-4"}},
      {{"bob_radius", "0.3999"}},
      {{"theta0_deg", "180"}},
      {{"theta0_deg", "-180"}},
      {{"x0", "100"}},
      {{"x0", "-100"}},
      {{"thetadot0", "1e3"}},
      {{"thetadot0", "-1e3"}},
      {{"xdot0", "1e3"}},
      {{"xdot0", "-1e3"}},
      {{"k", "0"}, {"g", "0"}},
      {{"c_theta", "0"}},
      {{"c_theta", "1e6"}, {"duration", "0.05"}},
      {{"c_x", "0"}},
      {{"c_x", "1e6"}, {"duration", "0.05"}},
      {{"F0", "1e6"}, {"Omega", "1e-3"}},
      {{"F0", "-1e6"}, {"Omega", "1e4"}, {"duration", "1"}},
      {{"T0", "1e6"}, {"Omega", "1e-3"}},
      {{"T0", "-1e6"}, {"Omega", "1e4"}, {"duration", "1"}},
      {{"Omega", "0"}},
      {{"Omega", "1e4"}, {"duration", "1"}},
      {{"c_theta", "1e6"},
       {"c_x", "1e6"},
       {"F0", "1e6"},
       {"T0", "1e6"},
       {"Omega", "1e4"},
       {"duration", "0.05"}},
  };
}

/// Artifacts a suite builds once per build of `binary` (a fixture sweep),
/// shared with the other test processes ctest runs at the same time: under
/// a lock on `folder`.lock, `folder` is kept when it holds `probe` and the
/// stamp of this `binary` (its size and time); otherwise it is emptied and
/// `build(folder)` makes it again, stamped when it returns true. Returns
/// whether the artifacts are there.
inline bool shared_artifacts(const std::filesystem::path& folder, const std::string& binary,
                             const std::string& probe,
                             const std::function<bool(const std::filesystem::path&)>& build) {
  namespace fs = std::filesystem;
  fs::create_directories(folder.parent_path());
  const int lock = ::open((folder.string() + ".lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (lock >= 0) ::flock(lock, LOCK_EX);
  const std::string stamp = fmt::format("{} {}", fs::file_size(binary),
                                        fs::last_write_time(binary).time_since_epoch().count());
  bool ok = read_text(folder / "stamp") == stamp && fs::exists(folder / probe);
  if (!ok) {
    fs::remove_all(folder);
    fs::create_directories(folder);
    ok = build(folder);
    if (ok) std::ofstream(folder / "stamp") << stamp;
  }
  if (lock >= 0) ::close(lock);  // and the lock with it
  return ok;
}

}  // namespace modalbench::testing
