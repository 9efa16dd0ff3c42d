// `modalbench compare --variants`: two variants' runs compared, their jobs
// matched by scenario and dt, in one results folder or two, on the fixture
// sweep with MuJoCo's jobs copied as a second version of it
// (tests/report/versions_fixture.h): copies compare the same (exit 0), a
// first-order variant after a fourth-order one is worse (exit 1), a job one
// variant lacks is in one run only, and a variant a folder does not have is
// a one-line error naming the folder and its variants (exit 2).
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/report/versions_fixture.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using modalbench::testing::expect_one_line_error;
using modalbench::testing::read_json_file;
using modalbench::testing::read_text;

class CompareVariantsTest : public modalbench::testing::VersionsSweepTest {
 protected:
  CompareVariantsTest() : VersionsSweepTest("modalbench-compare-variants-test") {}

  modalbench::testing::CommandResult compare(const fs::path& a, const fs::path& b,
                                             const std::string& args) const {
    return modalbench::testing::run_command(
        MODALBENCH_CLI, fmt::format("compare '{}' '{}' {}", a.string(), b.string(), args), dir_);
  }
};

TEST_F(CompareVariantsTest, TwoVersionsInOneFolderCompareTheSame) {
  const fs::path s = shared_ / "sweep";
  const auto r = compare(
      s, s,
      fmt::format("--variants mujoco:euler,mujoco3:euler --out '{}'", (dir_ / "out").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("(variant mujoco:euler)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(variant mujoco3:euler)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("4 jobs in both runs, 0 in the before run only, 0 in the after run only"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("accuracy: no metric changed."), std::string::npos) << r.out;
  const Json c = read_json_file(dir_ / "out" / "compare.json");
  EXPECT_EQ(c["variants"], (Json{{"before", "mujoco:euler"}, {"after", "mujoco3:euler"}}));
  EXPECT_FALSE(c["worse"].get<bool>());
  bool version_row = false;
  for (const Json& v : c["versions"]) {
    if (v.at("what") == "engine_version") {
      version_row = true;
      EXPECT_EQ(v.at("before"), "2.2.2");
      EXPECT_EQ(v.at("after"), "3.3.8");
    }
  }
  EXPECT_TRUE(version_row) << c["versions"].dump();
  // Every job is named by the before variant.
  for (const Json& m : c.at("metrics")) EXPECT_EQ(m.at("engine"), "mujoco") << m.dump();
  EXPECT_NE(read_text(dir_ / "out" / "compare.md").find("(variant `mujoco3:euler`)"),
            std::string::npos);
}

TEST_F(CompareVariantsTest, AcrossFoldersAndTheWorseDirection) {
  const fs::path plain = shared_ / "plain", s = shared_ / "sweep";
  EXPECT_EQ(compare(plain, s, "--variants mujoco:rk4,mujoco3:rk4").exit_code, 0);
  // Euler after RK4: larger errors, exit 1; RK4 after Euler: better, exit 0.
  const auto worse = compare(plain, s, "--variants mujoco:rk4,mujoco3:euler");
  EXPECT_EQ(worse.exit_code, 1) << worse.err;
  EXPECT_NE(worse.out.find("WORSE:"), std::string::npos) << worse.out;
  EXPECT_EQ(compare(s, plain, "--variants mujoco3:euler,mujoco:rk4").exit_code, 0);
}

TEST_F(CompareVariantsTest, AJobOneVariantLacksIsInOneRunOnly) {
  fs::copy(shared_ / "sweep", dir_ / "s", fs::copy_options::recursive);
  Json summary = read_json_file(dir_ / "s" / "summary.json");
  Json kept = Json::array();
  for (const Json& row : summary) {
    if (!(row.at("engine") == "mujoco3" && row.at("variant") == "euler" &&
          row.at("scenario") == "damped" && row.at("dt").get<double>() == 0.01)) {
      kept.push_back(row);
    }
  }
  modalbench::testing::write_json_file(dir_ / "s" / "summary.json", kept);
  const auto r = compare(dir_ / "s", dir_ / "s", "--variants mujoco:euler,mujoco3:euler");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 jobs in both runs, 1 in the before run only"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("mujoco3:euler has no job of this scenario and dt"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("observed order not compared: 1 of the jobs"), std::string::npos) << r.out;
}

TEST_F(CompareVariantsTest, AVariantNotInTheFolderIsNamedWithTheFoldersVariants) {
  const fs::path plain = shared_ / "plain";
  const auto r = compare(plain, plain, "--variants mujoco:euler,mujoco3:euler");
  expect_one_line_error(
      r, fmt::format("--variants mujoco3:euler: AFTER_DIR {} has no job of it (its variants: "
                     "mujoco:euler, mujoco:rk4)",
                     plain.string()));
  expect_one_line_error(compare(plain, plain, "--variants mujoco:euler"),
                        "--variants mujoco:euler: give two variants, BEFORE,AFTER");
  expect_one_line_error(compare(plain, plain, "--variants mujoco,mujoco:rk4"),
                        "--variants mujoco: not a variant: give engine:variant");
}

}  // namespace
