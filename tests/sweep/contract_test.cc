// Tests the results contract of sweep, merge and modalbench-bench the way an
// adversary would: clashing matrices, damaged and wrong-shaped files of
// every kind the tools read back, settings of the wrong type, full disks,
// killed processes. Each case asserts the exit code (2 bad input, 1 any other
// failure), a one-line message naming the file, option or field, that
// nothing half-written is left, and that nothing finished is lost.
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bench/common/output_file.h"
#include "engines/registry.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using modalbench::testing::CommandResult;
using modalbench::testing::read_text;

void write_text(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// Files a failed or interrupted write would leave: temporaries, staging
// folders.
std::vector<std::string> leftovers(const fs::path& root) {
  std::vector<std::string> found;
  std::error_code ec;
  if (!fs::exists(root, ec)) return found;
  for (auto it = fs::recursive_directory_iterator(root, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.find(".tmp-") != std::string::npos || name.find(".partial-") != std::string::npos ||
        name.find(".merging-") != std::string::npos) {
      found.push_back(it->path().string());
    }
  }
  return found;
}

class ContractTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const auto& ev : modalbench::all_variants()) {
      if (variant_.empty()) variant_ = ev.full_name();
    }
    if (variant_.empty()) GTEST_SKIP() << "no engine variant registered";
    dir_ = modalbench::testing::fresh_test_dir("modalbench-contract-test");
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // A small sweep of one variant: two scenarios, two steps.
  std::string matrix() const {
    return fmt::format("--engines '{}' --scenarios paper,mode1 --dt 1e-2,5e-3 --duration 0.3",
                       variant_);
  }

  CommandResult cli(const std::string& args, const std::string& env = "") const {
    return modalbench::testing::run_command(
        "env", fmt::format("{} '{}' {}", env.empty() ? "-u NONE" : env, MODALBENCH_CLI, args),
        dir_);
  }

  // A finished sweep to damage, in a folder of its own.
  fs::path sweep_into(const std::string& name) const {
    const fs::path out = dir_ / name;
    const CommandResult r = cli(fmt::format("sweep {} --out '{}'", matrix(), out.string()));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  }

  // Each job's results without the wall-clock fields.
  static Json results(const fs::path& out) {
    Json r = Json::object();
    for (const Json& row : Json::parse(read_text(out / "summary.json"))) {
      Json m = Json::parse(read_text(out / row["folder"].get<std::string>() / "metrics.json"));
      m.erase("wall_seconds");
      m.erase("ns_per_step");
      r[row["folder"].get<std::string>()] = m;
    }
    return r;
  }

  std::string variant_;
  fs::path dir_;
};

// Exit code 2 (or `code`), one line on stderr holding every fragment.
void expect_refusal(const CommandResult& r, std::initializer_list<std::string> fragments,
                    int code = 2) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
  for (const std::string& f : fragments) {
    EXPECT_NE(r.err.find(f), std::string::npos) << "no '" << f << "' in: " << r.err;
  }
  EXPECT_EQ(r.err.find("json.exception"), std::string::npos) << "a raw library message: " << r.err;
}

// ---- jobs that clash ---------------------------------------------------------

TEST_F(ContractTest, AMatrixWhoseJobsWouldShareAFolderIsRefusedBeforeAnyJob) {
  const std::string copy = (dir_ / "copy.toml").string();
  // A copy of paper.toml, as the README suggests starting one: it keeps
  // name = "paper".
  fs::copy_file(fs::path(MODALBENCH_SOURCE_DIR) / "scenarios/paper.toml", copy);
  struct Case {
    std::string args;
    std::vector<std::string> named;
  };
  const std::vector<Case> cases = {
      {"--scenarios paper,paper --dt 1e-2", {"'paper'", "twice"}},
      {"--scenarios paper --dt 1e-3,0.001", {"0.001", "twice"}},
      {"--scenarios paper --dt 1e-2,0.010", {"0.01", "twice"}},
      {fmt::format("--scenarios 'paper,{}' --dt 1e-2", copy), {"'paper'", copy, "both named"}},
  };
  for (const Case& c : cases) {
    const fs::path out = dir_ / "clash";
    const CommandResult r = cli(fmt::format("sweep --engines '{}' {} --duration 0.1 --out '{}'",
                                            variant_, c.args, out.string()));
    SCOPED_TRACE(c.args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    for (const std::string& n : c.named) EXPECT_NE(r.err.find(n), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "a job ran";
  }
}

// ---- settings of the wrong type or empty -------------------------------------

TEST_F(ContractTest, SweepFileSettingsOfTheWrongTypeOrRangeAreErrors) {
  const std::string base = fmt::format(
      "engines = [\"{}\"]\nscenarios = [\"paper\"]\ndt = [1e-2]\nduration = 0.1\n", variant_);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"timeout = \"1\"\n", "timeout"},
      {"timeout = -3\n", "timeout"},
      {"timeout = 1e9\n", "timeout"},
      {"trajectory_rows = 2.5\n", "trajectory_rows"},
      {"trajectory_rows = 1\n", "trajectory_rows"},
      {"trajectory_rows = \"1000\"\n", "trajectory_rows"},
      {"trajectory_digits = 20\n", "trajectory_digits"},
      {"trajectory_digits = 1.5\n", "trajectory_digits"},
      {"unknown_key = 1\n", "unknown_key"},
      {"scenario_dt = 3\n", "scenario_dt"},
      {"[scenario_dt]\nmode1 = [1e-2]\n", "scenario_dt.mode1: 'mode1' is not in scenarios"},
      {"[scenario_dt]\npaper = []\n", "scenario_dt.paper"},
      {"[scenario_dt]\npaper = [1e-2, -1]\n", "scenario_dt.paper holds -1"},
      {"[scenario_dt]\npaper = \"1e-2\"\n", "scenario_dt.paper"},
  };
  for (const auto& [line, field] : cases) {
    const std::string file = (dir_ / "s.toml").string();
    write_text(file, base + line);
    SCOPED_TRACE(line);
    const fs::path out = dir_ / "never";
    expect_refusal(cli(fmt::format("sweep --config '{}' --out '{}'", file, out.string())),
                   {file, field});
    EXPECT_FALSE(fs::exists(out));
  }
  // duration of the wrong type: the file's own line, replaced.
  const std::string file = (dir_ / "d.toml").string();
  write_text(file, fmt::format("engines = [\"{}\"]\nscenarios = [\"paper\"]\ndt = [1e-2]\n"
                               "duration = \"5\"\n",
                               variant_));
  expect_refusal(cli(fmt::format("sweep --config '{}' --out '{}'", file, (dir_ / "x").string())),
                 {file, "duration"});
}

TEST_F(ContractTest, ASweepFileThatIsNotAFileIsRefusedNotRead) {
  const fs::path fifo = dir_ / "pipe.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  for (const auto& [path, what] : std::vector<std::pair<std::string, std::string>>{
           {dir_.string(), "folder"}, {fifo.string(), "FIFO"}, {"/dev/zero", "device"}}) {
    SCOPED_TRACE(path);
    expect_refusal(cli(fmt::format("sweep --config '{}' --out '{}'", path, (dir_ / "x").string())),
                   {"--config", path, what});
  }
}

TEST_F(ContractTest, EmptyOptionsAreErrorsNotTheDefaultMatrix) {
  const fs::path out = dir_ / "never";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--engines ''", "--engines"},
      {"--scenarios ''", "--scenarios"},
      {"--dt ''", "--dt"},
      {"--dt 1e-2,", "--dt"},
      {"--duration ''", "--duration"},
      {"--shard ''", "--shard"},
      {"--engines 'a,,b'", "--engines"},
  };
  for (const auto& [args, option] : cases) {
    SCOPED_TRACE(args);
    expect_refusal(cli(fmt::format("sweep {} --out '{}'", args, out.string())), {option});
    EXPECT_FALSE(fs::exists(out));
  }
  expect_refusal(cli("sweep --out ''"), {"--out"});
}

// ---- resume that checks what it finds ------------------------------------------

TEST_F(ContractTest, ResumeRunsAgainEveryJobWhoseFilesAreNotWhole) {
  const fs::path whole = sweep_into("whole");
  const Json expected = results(whole);
  const Json rows = Json::parse(read_text(whole / "summary.json"));
  ASSERT_EQ(rows.size(), 4u);
  const fs::path damaged = dir_ / "damaged";
  fs::copy(whole, damaged, fs::copy_options::recursive);
  auto folder = [&](std::size_t i) { return damaged / rows[i]["folder"].get<std::string>(); };
  // Four kinds of damage, one job each.
  fs::remove(folder(0) / "metrics.json");
  const std::string traj = read_text(folder(1) / "trajectory.csv");
  write_text(folder(1) / "trajectory.csv", traj.substr(0, traj.size() / 2));
  write_text(folder(2) / "status.json", "{\"status\": ");
  Json failed = Json::parse(read_text(folder(3) / "status.json"));
  failed["status"] = "failed";
  failed["message"] = "writing metrics.json: No space left on device";
  write_text(folder(3) / "status.json", failed.dump());

  // Before the resume, the summary rebuilt from the folders says so.
  const CommandResult r =
      cli(fmt::format("sweep {} --resume --out '{}'", matrix(), damaged.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("(4 to run)"), std::string::npos) << r.err;
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NE(r.err.find(rows[i]["folder"].get<std::string>() + " runs again"), std::string::npos)
        << r.err;
  }
  EXPECT_EQ(results(damaged), expected);
  for (const Json& row : Json::parse(read_text(damaged / "summary.json"))) {
    EXPECT_EQ(row["status"], "ok") << row.dump();
    EXPECT_TRUE(row["rms_theta_vs_nonlinear"].is_number()) << row.dump();
  }
  EXPECT_TRUE(leftovers(damaged).empty());
}

TEST_F(ContractTest, ASummaryNeverMarksOkAJobWithoutItsResults) {
  const fs::path out = sweep_into("r");
  const Json rows = Json::parse(read_text(out / "summary.json"));
  fs::remove(out / rows[0]["folder"].get<std::string>() / "metrics.json");
  // A shard of nothing new rewrites the summary from the folders: merge.
  const fs::path merged = dir_ / "merged";
  const CommandResult r = cli(fmt::format("merge '{}' --out '{}'", out.string(), merged.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("metrics.json"), std::string::npos) << r.err;
  const Json after = Json::parse(read_text(merged / "summary.json"));
  EXPECT_EQ(after[0]["status"], "not_run") << after[0].dump();
  for (std::size_t i = 1; i < after.size(); ++i) EXPECT_EQ(after[i]["status"], "ok");
}

// ---- JSON of the wrong shape -------------------------------------------------------

TEST_F(ContractTest, AManifestOfTheWrongShapeIsNamedNeverTrusted) {
  const fs::path good = sweep_into("good");
  const Json manifest = Json::parse(read_text(good / "manifest.json"));
  auto with = [&](const std::function<void(Json&)>& change) {
    Json m = manifest;
    change(m);
    return m.dump();
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{}", "inputs"},
      {"[]", "manifest.json"},
      {"null", "manifest.json"},
      {"7", "manifest.json"},
      {"{\"inputs\": ", "not JSON"},
      {"", "not JSON"},
      {with([](Json& m) { m["inputs"] = Json::array(); }), "inputs"},
      {with([](Json& m) { m["inputs"]["dt"] = "1e-2"; }), "inputs.dt"},
      {with([](Json& m) {
         m["inputs"]["dt"] = Json::array({1e-2, -1});
       }),
       "inputs.dt[1]"},
      {with([](Json& m) { m["inputs"]["engines"] = Json::array({1}); }), "inputs.engines[0]"},
      {with([](Json& m) { m["inputs"].erase("scenarios"); }), "inputs.scenarios"},
      {with([](Json& m) { m["inputs"]["timeout"] = "300"; }), "inputs.timeout"},
      {with([](Json& m) { m["inputs"]["trajectory_rows"] = 2.5; }), "inputs.trajectory_rows"},
      {with([](Json& m) { m["shard"] = 3; }), "shard"},
      {with([](Json& m) { m["engines"] = "all"; }), "engines"},
  };
  for (const auto& [text, field] : cases) {
    SCOPED_TRACE(text.substr(0, 60));
    const fs::path bad = dir_ / "bad";
    fs::remove_all(bad);
    fs::copy(good, bad, fs::copy_options::recursive);
    write_text(bad / "manifest.json", text);
    const std::string file = (bad / "manifest.json").string();
    expect_refusal(cli(fmt::format("sweep {} --resume --out '{}'", matrix(), bad.string())),
                   {file, field});
    const fs::path merged = dir_ / "merged";
    expect_refusal(cli(fmt::format("merge '{}' --out '{}'", bad.string(), merged.string())),
                   {file, field});
    EXPECT_FALSE(fs::exists(merged)) << "merge left an --out behind";
    // The report names it too, and still reports from the summary.
    fs::remove(bad / "summary.json");
    expect_refusal(
        cli(fmt::format("report '{}' --out '{}'", bad.string(), (dir_ / "report").string())),
        {"manifest.json"});
  }
}

TEST_F(ContractTest, DamagedJobFilesOfEveryKindAreReportedAsDamaged) {
  const fs::path good = sweep_into("good");
  const std::string folder =
      Json::parse(read_text(good / "summary.json"))[0]["folder"].get<std::string>();
  const Json metrics = Json::parse(read_text(good / folder / "metrics.json"));
  auto metrics_with = [&](const std::function<void(Json&)>& change) {
    Json m = metrics;
    change(m);
    return m.dump();
  };
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"status.json", "[]", "status.json"},
      {"status.json", "{\"status\": \"fine\", \"message\": \"\"}", "status"},
      {"status.json", "{\"status\": \"ok\"}", "message"},
      {"status.json", "{\"status\": 3, \"message\": \"\"}", "status"},
      {"metrics.json", "{}", "metrics.json"},
      {"metrics.json", "not json", "not JSON"},
      {"metrics.json", metrics_with([](Json& m) { m["steps"] = "30"; }), "steps"},
      {"metrics.json", metrics_with([](Json& m) { m["errors"] = nullptr; }), "errors"},
      {"metrics.json",
       metrics_with([](Json& m) { m["errors"]["vs_nonlinear"]["rms"]["theta"] = "x"; }),
       "errors.vs_nonlinear.rms.theta"},
      {"metrics.json", metrics_with([](Json& m) { m["measured_omega_rad_s"] = {1.0}; }),
       "measured_omega_rad_s"},
      {"trajectory.csv", "", "trajectory.csv"},
      {"trajectory.csv", "t,theta,x,thetadot\n0,0.1", "trajectory.csv"},
      {"trajectory.csv", "garbage\n", "trajectory.csv"},
  };
  for (const auto& [file, text, named] : cases) {
    SCOPED_TRACE(file + ": " + text.substr(0, 50));
    const fs::path bad = dir_ / "bad";
    fs::remove_all(bad);
    fs::copy(good, bad, fs::copy_options::recursive);
    write_text(bad / folder / file, text);
    // The rebuilt summary (merge writes one) marks the job, naming the file.
    const fs::path merged = dir_ / "merged";
    fs::remove_all(merged);
    const CommandResult r =
        cli(fmt::format("merge '{}' --out '{}'", bad.string(), merged.string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
    const Json rows = Json::parse(read_text(merged / "summary.json"));
    EXPECT_EQ(rows[0]["status"], "not_run") << rows[0].dump();
    EXPECT_FALSE(fs::exists(merged / folder)) << "a damaged job was merged";
    // And --resume runs it again, to the same result.
    const CommandResult again =
        cli(fmt::format("sweep {} --resume --out '{}'", matrix(), bad.string()));
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_NE(again.err.find("(1 to run)"), std::string::npos) << again.err;
    EXPECT_EQ(results(bad), results(good));
  }
}

// ---- merge that can be retried and keeps provenance ------------------------------

TEST_F(ContractTest, MergeRefusesAFullOutAndKeepsTheShardsProvenance) {
  const fs::path a = dir_ / "a";
  const fs::path b = dir_ / "b";
  for (const auto& [shard, out] : {std::pair{"1/2", a}, std::pair{"2/2", b}}) {
    const CommandResult r =
        cli(fmt::format("sweep {} --shard {} --out '{}'", matrix(), shard, out.string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const fs::path full = dir_ / "full";
  fs::create_directories(full);
  write_text(full / "notes.txt", "mine");
  expect_refusal(
      cli(fmt::format("merge '{}' '{}' --out '{}'", a.string(), b.string(), full.string())),
      {"--out", full.string()});
  EXPECT_EQ(read_text(full / "notes.txt"), "mine");

  // A merge that fails part-way leaves no --out, and a retry works.
  const fs::path out = dir_ / "merged";
  write_text(b / "manifest.json", "{");
  expect_refusal(
      cli(fmt::format("merge '{}' '{}' --out '{}'", a.string(), b.string(), out.string())),
      {"manifest.json"});
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(leftovers(dir_).empty());
  const Json shard_manifest = Json::parse(read_text(a / "manifest.json"));
  Json fixed = shard_manifest;
  fixed["shard"] = "2/2";
  write_text(b / "manifest.json", fixed.dump());
  const CommandResult r =
      cli(fmt::format("merge '{}' '{}' --out '{}'", a.string(), b.string(), out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json m = Json::parse(read_text(out / "manifest.json"));
  ASSERT_EQ(m["shards"].size(), 2u);
  for (const char* key : {"git_commit", "compiler", "cpu", "cxx_flags"}) {
    EXPECT_EQ(m[key], shard_manifest[key]) << key;
    EXPECT_EQ(m["shards"][0][key], shard_manifest[key]) << key;
  }
  EXPECT_EQ(m["shards"][0]["shard"], "1/2");
  EXPECT_EQ(m["date"], shard_manifest["date"]);
  EXPECT_TRUE(m["merged_on"].contains("date"));
  EXPECT_EQ(Json::parse(read_text(out / "summary.json")).size(), 4u);
}

// ---- full disks ---------------------------------------------------------------------

// A tmpfs of `kib` KiB mounted at `path` while it lives (root only).
class SmallDisk {
 public:
  SmallDisk(const fs::path& path, int kib) : path_(path) {
    fs::create_directories(path_);
    mounted_ =
        ::mount("tmpfs", path_.c_str(), "tmpfs", 0, fmt::format("size={}k", kib).c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  // Fills it but for `spare` bytes, with one more file.
  void fill(std::size_t spare) {
    const auto space = fs::space(path_);
    const auto n = space.available > spare ? space.available - spare : 0;
    std::ofstream out(path_ / fmt::format("filler{}", ++fills_), std::ios::binary);
    const std::string block(4096, 'x');
    for (std::uintmax_t w = 0; w + block.size() <= n; w += block.size()) out << block;
  }

 private:
  fs::path path_;
  bool mounted_ = false;
  int fills_ = 0;
};

TEST_F(ContractTest, OnAFullDiskEveryWriterFailsWholeAndLeavesNothing) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  SmallDisk disk(dir_ / "disk", 256);
  if (!disk.mounted()) GTEST_SKIP() << "could not mount a tmpfs here";
  disk.fill(16 * 1024);
  // run --out: a trajectory of ~300 rows does not fit.
  const fs::path run_out = dir_ / "disk" / "run";
  const CommandResult run = cli(fmt::format(
      "run --engine '{}' --scenario paper --duration 3 --out '{}'", variant_, run_out.string()));
  expect_refusal(run, {"No space left"}, 1);
  EXPECT_FALSE(fs::exists(run_out / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(run_out / "metrics.json"));
#ifdef MODALBENCH_BENCH
  // modalbench-bench --benchmark_out, with room for less than its JSON.
  disk.fill(1024);
  const fs::path bench_out = dir_ / "disk" / "bench.json";
  const CommandResult bench = modalbench::testing::run_command(
      MODALBENCH_BENCH,
      fmt::format("--benchmark_filter='^floor/' --benchmark_min_time=0.001 --benchmark_out='{}'",
                  bench_out.string()),
      dir_);
  EXPECT_EQ(bench.exit_code, 1) << bench.err;
  EXPECT_NE(bench.err.find("No space left"), std::string::npos) << bench.err;
  EXPECT_FALSE(fs::exists(bench_out));
#endif
  // A sweep: the jobs that do not fit fail, naming the cause; none is
  // recorded ok without its files.
  const fs::path sweep_out = dir_ / "disk" / "sweep";
  const CommandResult sweep = cli(fmt::format("sweep {} --out '{}'", matrix(), sweep_out.string()));
  EXPECT_NE(sweep.err.find("No space left"), std::string::npos) << sweep.err;
  if (fs::exists(sweep_out / "summary.json")) {
    for (const Json& row : Json::parse(read_text(sweep_out / "summary.json"))) {
      if (row["status"] != "ok") continue;
      EXPECT_TRUE(fs::exists(sweep_out / row["folder"].get<std::string>() / "metrics.json"));
    }
  }
  // A merge onto the full disk leaves no --out.
  const fs::path shard = sweep_into("shard");
  const fs::path merged = dir_ / "disk" / "merged";
  const CommandResult merge =
      cli(fmt::format("merge '{}' --out '{}'", shard.string(), merged.string()));
  EXPECT_EQ(merge.exit_code, 1) << merge.err;
  EXPECT_NE(merge.err.find("No space left"), std::string::npos) << merge.err;
  EXPECT_FALSE(fs::exists(merged));
  EXPECT_TRUE(leftovers(dir_ / "disk").empty());
}

#ifdef MODALBENCH_BENCH
TEST_F(ContractTest, AnOutputThatIsNotAFileIsRefusedNotReplaced) {
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const CommandResult r = modalbench::testing::run_command(
      MODALBENCH_BENCH, fmt::format("--benchmark_filter=none --benchmark_out='{}'", fifo.string()),
      dir_);
  expect_refusal(r, {"--benchmark_out", fifo.string(), "FIFO"});
  EXPECT_TRUE(fs::is_fifo(fifo));
}
#endif

// ---- leftovers ----------------------------------------------------------------------

// The processes whose parent is `parent`, from /proc.
std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = read_text(e.path() / "stat");
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream in(stat.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    in >> state >> ppid;
    if (ppid == parent) out.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return out;
}

// Whether `pid` has ended (gone, or a zombie nobody has reaped yet).
bool ended(pid_t pid) {
  const std::string stat = read_text(fmt::format("/proc/{}/stat", pid));
  const auto close = stat.rfind(')');
  return stat.empty() || close == std::string::npos || stat.substr(close + 2, 1) == "Z";
}

TEST_F(ContractTest, AKilledSweepTakesItsJobsWithIt) {
  const std::string out = (dir_ / "r").string();
  const std::string fault = variant_ + "=hang";
  const pid_t sweep = ::fork();
  ASSERT_GE(sweep, 0);
  if (sweep == 0) {
    ::setenv("MODALBENCH_TEST_FAULT", fault.c_str(), 1);
    ::freopen("/dev/null", "w", stderr);
    ::execl(MODALBENCH_CLI, "modalbench", "sweep", "--engines", variant_.c_str(), "--scenarios",
            "paper,mode1", "--dt", "1e-2,5e-3", "--duration", "0.3", "--jobs", "2", "--out",
            out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Its two jobs hang until something ends them.
  std::vector<pid_t> jobs;
  for (int i = 0; i < 400 && jobs.size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    jobs = children_of(sweep);
  }
  ASSERT_EQ(jobs.size(), 2u);
  ::kill(sweep, SIGKILL);
  ::waitpid(sweep, nullptr, 0);
  bool gone = false;
  for (int i = 0; i < 200 && !gone; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    gone = ended(jobs[0]) && ended(jobs[1]);
  }
  EXPECT_TRUE(gone) << "jobs outlived the sweep";
  for (pid_t p : jobs) ::kill(p, SIGKILL);  // should the test fail, not leave them running
}

TEST_F(ContractTest, AKilledReportOrMergeLeavesNothingTheNextOneKeeps) {
  const fs::path good = sweep_into("good");
  // What a killed report and a killed merge leave: staging folders named
  // after a process that is gone.
  pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const fs::path stale_report = dir_ / fmt::format(".report.partial-{}", dead);
  const fs::path stale_merge = dir_ / fmt::format(".merged.partial-{}", dead);
  fs::create_directories(stale_report / "figures");
  fs::create_directories(stale_merge);
  // Each carries the marker of a folder being built, which makes it the tool's.
  modalbench::write_staging_marker(stale_report, "report");
  modalbench::write_staging_marker(stale_merge, "merge");
  const CommandResult r =
      cli(fmt::format("report '{}' --out '{}'", good.string(), (dir_ / "report").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(stale_report));
  ASSERT_EQ(cli(fmt::format("merge '{}' --out '{}'", good.string(), (dir_ / "merged").string()))
                .exit_code,
            0);
  EXPECT_FALSE(fs::exists(stale_merge));
  EXPECT_TRUE(leftovers(dir_).empty());
}

}  // namespace
