// What the tests of `modalbench score` share: the command line run as a
// user runs it, the worked example, and a valid `paper` file to damage.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/integrators.h"
#include "scenarios/scenario.h"
#include "tests/support.h"

namespace modalbench::score_testing {

namespace fs = std::filesystem;
using modalbench::PlanarState;
using modalbench::testing::fresh_test_dir;
using modalbench::testing::read_text;
using modalbench::testing::run_command;
using Json = nlohmann::ordered_json;

inline const fs::path kSource = MODALBENCH_SOURCE_DIR;
inline const std::string kScript = (kSource / "scripts" / "example-trajectory.py").string();

inline modalbench::testing::CommandResult cli(const std::string& args, const fs::path& dir) {
  return run_command(MODALBENCH_CLI, args, dir);
}

// The worked example, run as the README runs it.
inline modalbench::testing::CommandResult python(const std::string& args, const fs::path& dir) {
  return run_command(MODALBENCH_PYTHON3,
                     fmt::format("'{}' --modalbench '{}' {}", kScript, MODALBENCH_CLI, args), dir);
}

inline void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// A valid file of `paper` over `steps` steps of semi-implicit Euler at dt
// 1e-3 (every digit), with `header` lines first; `edit` may change a row's
// text (row 0 is the initial state).
inline std::string paper_file(int steps,
                              const std::string& header = "# scenario: paper\n# dt: 0.001\n",
                              const std::function<void(int, std::string&)>& edit = {}) {
  const modalbench::Scenario s = modalbench::find_scenario("paper");
  std::string text = header + "t,theta,x,thetadot,xdot\n";
  PlanarState q = s.initial_state();
  for (int k = 0; k <= steps; ++k) {
    if (k > 0) q = modalbench::semi_implicit_euler_step(s.parameters, q, 1e-3, (k - 1) * 1e-3);
    std::string row = fmt::format("{},{},{},{},{}", k * 1e-3, q.theta, q.x, q.thetadot, q.xdot);
    if (edit) edit(k, row);
    text += row + "\n";
  }
  return text;
}

// Where the nth comma of a row is (from 1).
inline std::size_t nth_comma(const std::string& row, int n) {
  std::size_t at = std::string::npos;
  for (int i = 0; i < n; ++i) at = row.find(',', at == std::string::npos ? 0 : at + 1);
  return at;
}

// The error `score` gives for `text`: exit 2 and one line on stderr.
inline std::string score_error(const std::string& text, const fs::path& dir,
                               const std::string& extra = "--set duration=0.01") {
  write_file(dir / "bad.csv", text);
  const auto r =
      cli(fmt::format("score --trajectory '{}' {}", (dir / "bad.csv").string(), extra), dir);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  return r.err;
}

inline Json score_json(const fs::path& file, const std::string& extra, const fs::path& dir) {
  const auto r = cli(fmt::format("score --trajectory '{}' --json {}", file.string(), extra), dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? Json::parse(r.out) : Json();
}

#define EXPECT_HAS(text, part) EXPECT_NE((text).find(part), std::string::npos) << (text)

}  // namespace modalbench::score_testing
