// Job identity (issue 28, class 4): a job folder's files say which job of
// which sweep they belong to; resume, merge, report and score check it.
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "tests/adversarial/adversarial.h"

namespace modalbench::adversarial {
namespace {

namespace fs = std::filesystem;
using modalbench::testing::expect_one_line_error;
using modalbench::testing::read_text;
using Json = nlohmann::json;

const char* const kEuler = "mujoco-euler__paper__dt0.001";
const char* const kRk4 = "mujoco-rk4__paper__dt0.001";

class JobIdentityTest : public AdversarialTest {
 protected:
  void SetUp() override {
    AdversarialTest::SetUp();
    const auto r = run(fmt::format("{} --out r", kTwoJobSweep));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  Json status(const std::string& job) {
    return Json::parse(read_text(dir_ / "r" / job / "status.json"));
  }

  // The row of `job` in `folder`'s summary.json.
  Json row(const fs::path& folder, const std::string& job) {
    for (const Json& row : Json::parse(read_text(folder / "summary.json"))) {
      if (row["folder"] == job) return row;
    }
    return Json();
  }
};

TEST_F(JobIdentityTest, AJobFolderCopiedOntoAnotherIsDamage) {
  // The `cp -r` slip: euler's folder where rk4's was.
  fs::remove_all(dir_ / "r" / kRk4);
  fs::copy(dir_ / "r" / kEuler, dir_ / "r" / kRk4, fs::copy_options::recursive);
  const auto euler = snapshot(dir_ / "r" / kEuler);
  const std::string named =
      "belongs to another job: it records engine mujoco:euler (this job's: "
      "mujoco:rk4)";

  const auto report = run("report r --out rep");
  EXPECT_EQ(report.exit_code, 0) << report.err;
  EXPECT_NE(report.err.find(fmt::format("r/{}/status.json: {}", kRk4, named)), std::string::npos)
      << report.err;

  const auto merge = run("merge r --out m");
  EXPECT_EQ(merge.exit_code, 0) << merge.err;
  EXPECT_NE(merge.err.find(named), std::string::npos) << merge.err;
  EXPECT_EQ(row(dir_ / "m", kRk4)["status"], "not_run");
  EXPECT_FALSE(fs::exists(dir_ / "m" / kRk4));
  EXPECT_EQ(row(dir_ / "m", kEuler)["status"], "ok");

  const auto resumed = run(fmt::format("{} --out r --resume", kTwoJobSweep));
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find(fmt::format("{} runs again: ", kRk4)), std::string::npos)
      << resumed.err;
  EXPECT_NE(resumed.err.find("2 jobs (1 to run)"), std::string::npos) << resumed.err;
  EXPECT_EQ(status(kRk4)["identity"]["engine"], "mujoco:rk4");
  EXPECT_EQ(row(dir_ / "r", kRk4)["status"], "ok");
  expect_all_still_there(euler, dir_ / "r" / kEuler);
}

TEST_F(JobIdentityTest, AJobFolderWithoutAnIdentityIsDamage) {
  // As a status.json written before identities were.
  Json s = status(kRk4);
  s.erase("identity");
  std::ofstream(dir_ / "r" / kRk4 / "status.json") << s.dump(2) << "\n";
  const std::string named = "records no job identity";

  const auto report = run("report r --out rep");
  EXPECT_EQ(report.exit_code, 0) << report.err;
  EXPECT_NE(report.err.find(named), std::string::npos) << report.err;
  const auto merge = run("merge r --out m");
  EXPECT_EQ(merge.exit_code, 0) << merge.err;
  EXPECT_NE(merge.err.find(named), std::string::npos) << merge.err;
  const auto resumed = run(fmt::format("{} --out r --resume", kTwoJobSweep));
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find(fmt::format("{} runs again: ", kRk4)), std::string::npos)
      << resumed.err;
  EXPECT_TRUE(status(kRk4).contains("identity"));
}

TEST_F(JobIdentityTest, ShardsMergedKeepPassingTheCheck) {
  for (const char* shard : {"1/2", "2/2"}) {
    const auto r = run(fmt::format("{} --shard {} --out s{}", kTwoJobSweep, shard, shard[0]));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto merge = run("merge s1 s2 --out m");
  ASSERT_EQ(merge.exit_code, 0) << merge.err;
  EXPECT_EQ(merge.err.find("left out"), std::string::npos) << merge.err;
  EXPECT_EQ(row(dir_ / "m", kEuler)["status"], "ok");
  EXPECT_EQ(row(dir_ / "m", kRk4)["status"], "ok");
  // The shards' jobs are the merged sweep's: a resume finds nothing to run.
  const auto resumed = run(fmt::format("{} --out m --resume", kTwoJobSweep));
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("2 jobs (0 to run)"), std::string::npos) << resumed.err;
  // And the sweep's identity is what the shards share, not another sweep's.
  EXPECT_EQ(Json::parse(read_text(dir_ / "m" / kRk4 / "status.json"))["identity"]["sweep"],
            status(kRk4)["identity"]["sweep"]);
}

class ScoreIntoSweepTest : public JobIdentityTest {
 protected:
  void SetUp() override {
    JobIdentityTest::SetUp();
    const auto r =
        run("run --engine mujoco:rk4 --scenario paper --dt 1e-3 --set duration=0.05 --out one");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  Result score(const std::string& extra) {
    return run("score --trajectory one/trajectory.csv --scenario paper --set duration=0.05 " +
               extra + " --out r");
  }
};

TEST_F(ScoreIntoSweepTest, OtherScenarioValuesAreRefused) {
  const auto before = snapshot(dir_ / "r");
  const auto r = score("--set k=200 --name tool:x");
  expect_one_line_error(r,
                        "scored against scenario 'paper' with other values than this sweep's: "
                        "k = 200 where the sweep's is 100");
  // Both digests: the sweep's is the one its own jobs record.
  EXPECT_NE(r.err.find(status(kRk4)["identity"]["scenario_digest"].get<std::string>()),
            std::string::npos)
      << r.err;
  expect_all_still_there(before, dir_ / "r");
  EXPECT_FALSE(fs::exists(dir_ / "r" / "external-tool-x__paper__dt0.001"));
  // With the sweep's values it is filed, and the report shows it.
  ASSERT_EQ(score("--name tool:x").exit_code, 0);
  const Json s =
      Json::parse(read_text(dir_ / "r" / "external-tool-x__paper__dt0.001" / "status.json"));
  EXPECT_EQ(s["identity"]["sweep"], status(kRk4)["identity"]["sweep"]);
  EXPECT_EQ(s["identity"]["scenario_digest"], status(kRk4)["identity"]["scenario_digest"]);
}

// A job the sweep has no row for: a scenario it did not run, or a time
// step it did not run that scenario at.
TEST_F(ScoreIntoSweepTest, AScenarioOrTimeStepTheSweepDidNotRunIsRefused) {
  const auto before = snapshot(dir_ / "r");
  expect_one_line_error(
      run("score --trajectory one/trajectory.csv --scenario stiff --set duration=0.05 --name "
          "tool:x --out r"),
      "scenario 'stiff' is not one this sweep ran (paper)");
  ASSERT_EQ(run("run --engine mujoco:rk4 --scenario paper --dt 2e-3 --set duration=0.05 --out two")
                .exit_code,
            0);
  expect_one_line_error(run("score --trajectory two/trajectory.csv --scenario paper --set "
                            "duration=0.05 --name tool:x --out r"),
                        "dt 0.002 s is not one this sweep ran 'paper' at (0.001 s)");
  expect_all_still_there(before, dir_ / "r");
  EXPECT_EQ(snapshot(dir_ / "r").size(), before.size());
}

TEST_F(ScoreIntoSweepTest, ANativeJobIsNeverReplaced) {
  // A native job's folder under the external job's name (a copy), and a
  // name that claims a native variant: neither is replaced.
  fs::copy(dir_ / "r" / kRk4, dir_ / "r" / "external-tool-x__paper__dt0.001",
           fs::copy_options::recursive);
  const auto before = snapshot(dir_ / "r");
  expect_one_line_error(score("--name tool:x"),
                        "external-tool-x__paper__dt0.001 exists and is not an earlier external "
                        "job of tool:x on 'paper' at dt 0.001: it is not replaced");
  expect_one_line_error(score("--name mujoco:rk4"), "--name");
  expect_all_still_there(before, dir_ / "r");
}

TEST_F(ScoreIntoSweepTest, AnExternalJobCopiedFromAnotherSweepIsLeftOutOfTheReport) {
  ASSERT_EQ(score("--name tool:x").exit_code, 0);
  const auto other =
      run("sweep --engines mujoco:euler --scenarios paper --duration 0.05 --dt 1e-3 --out other");
  ASSERT_EQ(other.exit_code, 0) << other.err;
  fs::copy(dir_ / "r" / "external-tool-x__paper__dt0.001",
           dir_ / "other" / "external-tool-x__paper__dt0.001", fs::copy_options::recursive);
  const auto report = run("report other --out rep");
  EXPECT_EQ(report.exit_code, 0) << report.err;
  EXPECT_NE(report.err.find("external-tool-x__paper__dt0.001/status.json: belongs to another "
                            "job: it records sweep "),
            std::string::npos)
      << report.err;
  EXPECT_EQ(read_text(dir_ / "rep" / "README.md").find("tool:x"), std::string::npos);
}

}  // namespace
}  // namespace modalbench::adversarial
