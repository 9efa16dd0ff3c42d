// Tests modalbench report end to end on a small sweep (MuJoCo's variants and
// ODE's dWorldStep on `paper`, three time steps, 2 s) and a checked-in
// benchmark file: the page renders in headless Chromium with every figure
// loaded; README.md says the same; bad, partial and corrupt results folders
// give a clear message or a report that lists what is missing; text from
// the results is escaped.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using modalbench::testing::read_text;

const fs::path kBench = fs::path(MODALBENCH_SOURCE_DIR) / "tests/report/data/report_bench.json";

struct Result {
  int exit_code;
  std::string out;
  std::string err;
};

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

class ReportTest : public ::testing::Test {
 protected:
  // The fixture sweep, a few seconds (ten under the sanitizers), shared by
  // the test processes of one build (ctest runs each test in a process of its
  // own): made once under a lock, and again whenever modalbench is rebuilt.
  // The tests only read it, or copy it to damage the copy.
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / fmt::format("modalbench-report-test-{}", ::getpid());
    fs::remove_all(root_);
    fs::create_directories(root_);
    const fs::path shared = fs::path(MODALBENCH_TEST_ARTIFACTS) / "report-test-sweep";
    sweep_ = shared / "sweep";
    sweep_log_ = shared / "sweep.log";
    sweep_ok_ = modalbench::testing::shared_artifacts(
        shared, MODALBENCH_CLI, "sweep/summary.json", [](const fs::path& folder) {
          const std::string command = fmt::format(
              "'{}' sweep --engines 'mujoco:*,ode:step' --scenarios paper,damped --dt "
              "1e-2,3e-3,1e-3 --duration 2 --jobs 2 --out '{}' >/dev/null 2>'{}' </dev/null",
              MODALBENCH_CLI, (folder / "sweep").string(), (folder / "sweep.log").string());
          return std::system(command.c_str()) == 0;
        });
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  void SetUp() override {
    ASSERT_TRUE(sweep_ok_) << read_text(sweep_log_);
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
  }

  // A copy of the sweep to damage.
  fs::path copy_of_sweep() const {
    const fs::path to = dir_ / "sweep";
    fs::copy(sweep_, to, fs::copy_options::recursive);
    return to;
  }

  Result run(const std::string& args) const {
    const fs::path out = dir_ / "stdout";
    const fs::path err = dir_ / "stderr";
    const std::string command = fmt::format("'{}' {} >'{}' 2>'{}' </dev/null", MODALBENCH_CLI, args,
                                            out.string(), err.string());
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(out), read_text(err)};
  }

  Result report(const fs::path& results, const fs::path& out, bool bench = true) const {
    return run(fmt::format("report '{}' {} --out '{}'", results.string(),
                           bench ? fmt::format("--bench '{}'", kBench.string()) : "",
                           out.string()));
  }

  static inline fs::path root_;   // this process's test folders
  static inline fs::path sweep_;  // the shared fixture sweep
  static inline fs::path sweep_log_;
  static inline bool sweep_ok_ = false;
  fs::path dir_;
};

// The value of the first `name="..."` attribute in `html`, or nullopt.
std::optional<std::string> attribute(const std::string& html, const std::string& name) {
  const std::string key = name + "=\"";
  const auto at = html.find(key);
  if (at == std::string::npos) return std::nullopt;
  const auto begin = at + key.size();
  return html.substr(begin, html.find('"', begin) - begin);
}

// The text after the first `prefix` in `text`, up to the first character
// not in `chars`.
std::string run_of(const std::string& text, const std::string& prefix, const std::string& chars) {
  const auto at = text.find(prefix);
  if (at == std::string::npos) return "";
  const auto begin = at + prefix.size();
  const auto end = text.find_first_not_of(chars, begin);
  return text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

void expect_one_line_error(const Result& r, const std::string& fragment) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
}

TEST_F(ReportTest, TheVerdictComesFirstAndIsInReportJson) {
  const fs::path out = dir_ / "report";
  const Result r = report(sweep_, out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = read_text(out / "index.html");
  const auto verdict = html.find("<h2 id=\"verdict\">");
  ASSERT_NE(verdict, std::string::npos);
  EXPECT_LT(verdict, html.find("<figure"));
  EXPECT_LT(verdict, html.find("<h2 id=\"system\""));
  const Json v = Json::parse(read_text(out / "report.json"))["verdict"];
  ASSERT_EQ(v["engines"].size(), 2u);  // mujoco and ode
  EXPECT_EQ(v["engines"][0]["engine"], "mujoco");
  std::vector<std::string> needs;
  for (const Json& n : v["needs"]) {
    needs.push_back(n["id"]);
    EXPECT_FALSE(n["sentence"].get<std::string>().empty()) << n["id"];
  }
  EXPECT_EQ(needs,
            (std::vector<std::string>{"accuracy", "cost", "energy", "stability", "precision"}));
  // mujoco's most accurate variant at dt 1e-3 is its RK4, every variant double.
  EXPECT_EQ(v["engines"][0]["most_accurate"], "mujoco:rk4");
  EXPECT_EQ(v["engines"][0]["precision"], "double");
}

TEST_F(ReportTest, PageRendersInChromiumWithEveryFigureLoaded) {
  const fs::path out = dir_ / "report";
  const Result r = report(sweep_, out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json manifest = Json::parse(read_text(out / "report.json"));

  // Every figure the issue asks for, for every variant and engine.
  std::vector<std::string> images;
  for (const Json& f : manifest["figures"]) images.push_back(f["image"]);
  // The paper's figures one per engine (a row per variant), the errors,
  // energy and convergence one each (a panel per engine).
  const std::vector<std::string> expected = {
      "figures/modes.png",           "figures/time_per_step.png", "figures/work_precision.png",
      "figures/e1-mujoco_paper.png", "figures/e2-ode_paper.png",  "figures/error_time.png",
      "figures/energy_time.png",     "figures/convergence.png"};
  for (const std::string& e : expected) {
    EXPECT_NE(std::find(images.begin(), images.end(), e), images.end()) << e;
  }
  for (const std::string& image : images) {
    const std::string png = read_text(out / image);
    EXPECT_GT(png.size(), 5000u) << image;  // a drawn figure, not an empty frame
    EXPECT_EQ(png.substr(1, 3), "PNG") << image;
    const std::string script = fmt::format("plots/{}.gp", fs::path(image).stem().string());
    EXPECT_TRUE(fs::exists(out / script)) << script;
  }

  // The page needs nothing from the network, and has no script of its own.
  const std::string html = read_text(out / "index.html");
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);

  // A copy of the page with a checker: every image loaded, every in-page
  // link has its target, no unformatted number; the verdict goes into the DOM.
  const std::string checker = R"(<script>
window.addEventListener('load', () => {
  const bad = [];
  for (const img of document.images)
    if (!img.complete || img.naturalWidth === 0) bad.push('image ' + img.getAttribute('src'));
  for (const a of document.querySelectorAll('a[href^="#"]'))
    if (!document.getElementById(a.getAttribute('href').slice(1))) bad.push('anchor ' + a.getAttribute('href'));
  for (const a of document.querySelectorAll('a[href]:not([href^="#"])'))
    bad.push('link ' + a.getAttribute('href'));
  const m = document.body.innerText.match(/\b(nan|inf|NaN)\b/);
  if (m) bad.push('text ' + m[0]);
  if (document.querySelectorAll('table').length < 8) bad.push('tables missing');
  document.body.setAttribute('data-check', bad.length ? bad.join(' | ') : 'ok');
  document.body.setAttribute('data-images', String(document.images.length));
});
</script>)";
  std::string page = html;
  page.insert(page.rfind("</body>"), checker);
  write_text(out / "check.html", page);
  const fs::path profile = dir_ / "chromium-profile";
  const std::string flags = fmt::format(
      "--headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking "
      "--disable-component-update --disable-sync --user-data-dir='{}' --virtual-time-budget=10000",
      profile.string());
  const std::string dump = (dir_ / "dom.html").string();
  const std::string command =
      fmt::format("'{}' {} --dump-dom 'file://{}' >'{}' 2>'{}'", MODALBENCH_CHROMIUM, flags,
                  (out / "check.html").string(), dump, (dir_ / "chromium.log").string());
  ASSERT_EQ(std::system(command.c_str()), 0) << read_text(dir_ / "chromium.log");
  const std::string dom = read_text(dump);
  const std::optional<std::string> verdict = attribute(dom, "data-check");
  ASSERT_TRUE(verdict) << dom.substr(0, 500);
  // Links to the data files are the page's only other links: they must exist.
  std::vector<std::string> problems;
  std::size_t from = 0;
  while (from <= verdict->size()) {
    const auto bar = verdict->find(" | ", from);
    const std::string item = verdict->substr(from, bar == std::string::npos ? bar : bar - from);
    if (item.rfind("link ", 0) == 0) {
      if (!fs::exists(out / item.substr(5)))
        problems.push_back(fmt::format("missing file {}", item.substr(5)));
    } else if (item != "ok" && !item.empty()) {
      problems.push_back(item);
    }
    if (bar == std::string::npos) break;
    from = bar + 3;
  }
  EXPECT_TRUE(problems.empty()) << fmt::format("{}", fmt::join(problems, "; "));
  const std::optional<std::string> count = attribute(dom, "data-images");
  ASSERT_TRUE(count);
  EXPECT_EQ(std::stoul(*count), images.size());

  // A screenshot of the page, kept as the test's artifact.
  fs::create_directories(MODALBENCH_TEST_ARTIFACTS);
  const fs::path shot = fs::path(MODALBENCH_TEST_ARTIFACTS) / "report_test_page.png";
  const std::string screenshot =
      fmt::format("'{}' {} --window-size=1300,9000 --screenshot='{}' 'file://{}' >/dev/null 2>&1",
                  MODALBENCH_CHROMIUM, flags, shot.string(), (out / "index.html").string());
  EXPECT_EQ(std::system(screenshot.c_str()), 0);
  EXPECT_GT(fs::file_size(shot), 10000u);
}

TEST_F(ReportTest, ReadmeHasTheSameFiguresAndTables) {
  const fs::path out = dir_ / "report";
  ASSERT_EQ(report(sweep_, out).exit_code, 0);
  const std::string md = read_text(out / "README.md");
  const Json manifest = Json::parse(read_text(out / "report.json"));
  for (const Json& f : manifest["figures"]) {
    EXPECT_NE(md.find(fmt::format("]({})", f["image"].get<std::string>())), std::string::npos)
        << f["image"];
  }
  EXPECT_GE(manifest["tables"].size(), 9u);  // with the timings: all of them
  for (const char* heading : {"## Findings", "## Ranking", "## Convergence", "## Work-precision",
                              "## The eigen-solution and the paper"}) {
    EXPECT_NE(md.find(heading), std::string::npos) << heading;
  }
}

TEST_F(ReportTest, CopiedAnywhereTheFolderSaysWhatTheSystemIs) {
  const fs::path out = dir_ / "report";
  ASSERT_EQ(report(sweep_, out).exit_code, 0);
  const fs::path copy = dir_ / "elsewhere";
  fs::copy(out, copy, fs::copy_options::recursive);
  fs::remove_all(out);
  const std::string html = read_text(copy / "index.html");
  const std::string md = read_text(copy / "README.md");
  for (const std::string& page : {html, md}) {
    // The section comes first, with the equations and the scenario's numbers.
    EXPECT_LT(page.find("The system"), page.find("The run")) << page.substr(0, 400);
    EXPECT_NE(page.find("I thetaddot + m1 g L sin theta - k a cos theta (x - a sin theta) = 0"),
              std::string::npos);
    EXPECT_NE(page.find("The scenario paper, as its jobs recorded it"), std::string::npos);
    EXPECT_NE(page.find("Energy drift: (E(t) - E(0)) / E(0)"), std::string::npos);
    EXPECT_NE(page.find("Observed order:"), std::string::npos);
  }
  EXPECT_NE(html.find("<pre>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"model.html\">model.html</a>"), std::string::npos);
  EXPECT_NE(md.find("[model.html](model.html)"), std::string::npos);
  EXPECT_TRUE(read_text(copy / "model.html").starts_with("<!DOCTYPE html>"));
  // model.md is the project's specification, whole, under a line naming its commit.
  const std::string model = read_text(copy / "model.md");
  const std::string spec = read_text(fs::path(MODALBENCH_SOURCE_DIR) / "docs/model.md");
  ASSERT_FALSE(spec.empty());
  ASSERT_GT(model.size(), spec.size());
  EXPECT_EQ(model.substr(model.size() - spec.size()), spec);
  EXPECT_TRUE(model.starts_with("<!-- docs/model.md of modalbench commit ")) << model.substr(0, 80);
}

TEST_F(ReportTest, ConclusionsComeFromTheRun) {
  const fs::path out = dir_ / "report";
  ASSERT_EQ(report(sweep_, out).exit_code, 0);
  const std::string html = read_text(out / "index.html");
  // MuJoCo's RK4 is fourth order here, its Euler first order.
  const auto findings = html.find("Converge at their nominal order");
  ASSERT_NE(findings, std::string::npos);
  const std::string orders = html.substr(findings, html.find("</li>", findings) - findings);
  EXPECT_NEAR(std::stod(fmt::format("0{}", run_of(orders, "mujoco:rk4 ", "0123456789."))), 4.0, 0.3)
      << orders;
  EXPECT_NEAR(std::stod(fmt::format("0{}", run_of(orders, "mujoco:euler ", "0123456789."))), 1.0,
              0.3)
      << orders;
  // The fixture's cheapest step is mujoco:euler's 900 ns.
  EXPECT_NE(html.find("Cheapest step: mujoco:euler, 900 ns"), std::string::npos);
}

// The damping section's numbers are the sweep's: each variant's damping
// ratio minus the reference's, per mode and dt, signed (positive damps
// more), or "below resolution" within the estimator's error on the
// reference; without a damped job it says so.
TEST_F(ReportTest, TheDampingSectionIsComputedFromTheDampedJobs) {
  const fs::path out = dir_ / "report";
  ASSERT_EQ(report(sweep_, out).exit_code, 0);
  const std::string md = read_text(out / "README.md");
  const auto section = md.find("## Damping");
  ASSERT_NE(section, std::string::npos);
  const std::string damping = md.substr(section, md.find("\n## ", section + 4) - section);
  const Json summary = Json::parse(read_text(sweep_ / "summary.json"));
  double resolution = 0.0;
  for (const Json& row : summary) {
    if (row["scenario"] != "damped" || row["status"] != "ok") continue;
    for (const char* m : {"1", "2"}) {
      resolution =
          std::max(resolution, std::abs(row[std::string("reference_zeta_") + m].get<double>() -
                                        row[std::string("exact_zeta_") + m].get<double>()));
    }
  }
  ASSERT_GT(resolution, 0.0);
  const auto cell_of = [&](double d) {
    return std::abs(d) <= resolution ? std::string("below resolution") : fmt::format("{:+.2e}", d);
  };
  int checked = 0, resolved = 0, below = 0;
  for (const Json& row : summary) {
    if (row["scenario"] != "damped" || row["status"] != "ok") continue;
    const std::string variant = fmt::format("| {}:{} |", row["engine"].get<std::string>(),
                                            row["variant"].get<std::string>());
    const auto line_at = damping.find(variant);
    ASSERT_NE(line_at, std::string::npos) << variant;
    const std::string line = damping.substr(line_at, damping.find('\n', line_at) - line_at);
    const double d1 = row["measured_zeta_1"].get<double>() - row["reference_zeta_1"].get<double>();
    const double d2 = row["measured_zeta_2"].get<double>() - row["reference_zeta_2"].get<double>();
    const std::string cell = cell_of(d1) + ", " + cell_of(d2);
    EXPECT_NE(line.find(cell), std::string::npos) << line << " lacks " << cell;
    for (double d : {d1, d2}) (std::abs(d) <= resolution ? below : resolved) += 1;
    ++checked;
  }
  // Both kinds of cell are checked, a difference and one below resolution.
  EXPECT_GT(resolved, 0);
  EXPECT_GT(below, 0);
  EXPECT_EQ(checked, 12);  // four variants at three steps
  EXPECT_NE(damping.find("figures/numerical-damping.png"), std::string::npos);

  // The same sweep without its damped jobs.
  const fs::path sweep = copy_of_sweep();
  Json kept = Json::array();
  for (const Json& row : summary) {
    if (row["scenario"] != "damped") kept.push_back(row);
  }
  write_text(sweep / "summary.json", kept.dump(2));
  const fs::path out2 = dir_ / "report2";
  ASSERT_EQ(report(sweep, out2).exit_code, 0);
  EXPECT_NE(read_text(out2 / "README.md").find("The sweep has no job on the damped scenario"),
            std::string::npos);
}

// --frf adds the Bode plots and the peaks of each frequency response given;
// a folder that is not one is refused, naming its file.
// The cost-to-accuracy section is the table `modalbench cost` computes from
// the same sweep and benchmark: every variant at every target, the cheapest
// of each column in bold, unreached cells shown, and findings from it.
TEST_F(ReportTest, TheCostToAccuracySectionIsTheCostTable) {
  const fs::path out = dir_ / "report";
  ASSERT_EQ(report(sweep_, out).exit_code, 0);
  const std::string md = read_text(out / "README.md");
  const auto section = md.find("## Cost to accuracy");
  ASSERT_NE(section, std::string::npos);
  const std::string text = md.substr(section, md.find("\n## ", section + 4) - section);
  const Result cost = run(fmt::format("cost '{}' --bench '{}' --json --scenario paper",
                                      sweep_.string(), kBench.string()));
  ASSERT_EQ(cost.exit_code, 0) << cost.err;
  const Json table = Json::parse(cost.out);
  ASSERT_EQ(table.size(), 4u);  // mujoco's three variants and ode:step
  int reached = 0, unreached = 0;
  for (const Json& c : table) {
    const std::string variant =
        fmt::format("| {}:{} |", c["engine"].get<std::string>(), c["variant"].get<std::string>());
    const auto at = text.find(variant);
    ASSERT_NE(at, std::string::npos) << variant;
    const std::string line = text.substr(at, text.find('\n', at) - at);
    for (const Json& t : c["targets"]) {
      const Json& v = t["cpu_seconds_per_simulated_second"];
      if (v.is_number()) {
        ++reached;
        EXPECT_NE(line.find(fmt::format("{:.3e}", v.get<double>())), std::string::npos)
            << line << " lacks " << t;
      } else {
        ++unreached;
        const std::string why = t["reach"] == "not_reached"   ? "not reached"
                                : t["reach"] == "below_floor" ? "below the floor"
                                                              : "";
        if (!why.empty()) {
          EXPECT_NE(line.find(why), std::string::npos) << line;
        }
      }
    }
    // The evaluations per step beside the costs: MuJoCo's RK4 four, the others one.
    EXPECT_EQ(c["dynamics_evaluations_per_step"].get<double>(), c["variant"] == "rk4" ? 4.0 : 1.0)
        << variant;
  }
  EXPECT_GT(reached, 0);
  EXPECT_GT(unreached, 0);                        // first order at 1e-9 rad on these steps
  EXPECT_NE(text.find("**"), std::string::npos);  // the cheapest, in bold
  // The cheapest named; no factor over the next (ties are told by spreads).
  EXPECT_NE(text.find("rad on paper: cheapest "), std::string::npos) << text;
  EXPECT_EQ(text.find("times cheaper"), std::string::npos) << text;
  EXPECT_NE(text.find("Dynamics evaluations per simulated second"), std::string::npos);
  // The ranking says it uses these numbers.
  EXPECT_NE(md.find("as Cost to accuracy interpolates it"), std::string::npos);
}

TEST_F(ReportTest, FrequencyResponsesGetBodePlotsAndTheirPeaks) {
  const fs::path frf = dir_ / "frf";
  const Result made = run(fmt::format(
      "frf --engine ode:step --omega 3,3.3,3.36,3.42,4.5,5.9,6.0,6.1 --out '{}'", frf.string()));
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const fs::path out = dir_ / "report";
  const Result r = run(fmt::format("report '{}' --frf '{}' --out '{}'", sweep_.string(),
                                   frf.string(), out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string md = read_text(out / "README.md");
  EXPECT_NE(md.find("figures/bode-magnitude.png"), std::string::npos);
  EXPECT_NE(md.find("figures/bode-phase.png"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "figures" / "bode-magnitude.png"));
  const Json peaks = Json::parse(read_text(frf / "frf.json"))["peaks"];
  ASSERT_EQ(peaks.size(), 2u);
  for (const Json& p : peaks) {
    EXPECT_NE(
        md.find(fmt::format("| ode:step | 0.001 | {} | {:.8g} | {:.3e} |", p["mode"].get<int>(),
                            p["exact"]["omega"].get<double>(), p["engine_shift"].get<double>())),
        std::string::npos)
        << md.substr(md.find("## Frequency response"), 3000);
  }

  const fs::path not_frf = dir_ / "not-frf";
  fs::create_directories(not_frf);
  const Result bad = run(fmt::format("report '{}' --frf '{}' --out '{}'", sweep_.string(),
                                     not_frf.string(), (dir_ / "report2").string()));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find((not_frf / "frf.json").string()), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "report2"));
}

TEST_F(ReportTest, WithoutTimingsTheReportSaysWhatIsMissing) {
  const fs::path out = dir_ / "report";
  const Result r = report(sweep_, out, false);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json manifest = Json::parse(read_text(out / "report.json"));
  EXPECT_NE(manifest["missing"].dump().find("No timing benchmark was given"), std::string::npos);
  EXPECT_NE(r.err.find("No timing benchmark"), std::string::npos);
}

TEST_F(ReportTest, BadInputIsNamed) {
  expect_one_line_error(report(dir_ / "nowhere", dir_ / "r"), "nowhere: no such folder");
  fs::create_directories(dir_ / "empty");
  expect_one_line_error(report(dir_ / "empty", dir_ / "r"), "empty: is empty");
  fs::create_directories(dir_ / "junk");
  write_text(dir_ / "junk" / "manifest.json", "{not json");
  expect_one_line_error(report(dir_ / "junk", dir_ / "r"),
                        "summary.json: cannot read (No such file or directory)");
  expect_one_line_error(report(dir_ / "junk", dir_ / "r"), "manifest.json: is not JSON");
  // A summary of the wrong shape names the row and the field.
  const fs::path bad = dir_ / "bad-summary";
  fs::create_directories(bad);
  write_text(bad / "summary.json", R"([{"engine": "mujoco", "variant": 4}])");
  expect_one_line_error(report(bad, dir_ / "r"), "summary.json: [0].variant holds 4: must be text");
  // A benchmark file that is not one.
  write_text(dir_ / "bench.json", "[1, 2");
  expect_one_line_error(run(fmt::format("report '{}' --bench '{}' --out '{}'", sweep_.string(),
                                        (dir_ / "bench.json").string(), (dir_ / "r").string())),
                        "bench.json");
  // An --out that holds something else is left alone.
  fs::create_directories(dir_ / "mine");
  write_text(dir_ / "mine" / "notes.txt", "keep");
  expect_one_line_error(report(sweep_, dir_ / "mine"), "holds notes.txt");
  EXPECT_EQ(read_text(dir_ / "mine" / "notes.txt"), "keep");
  EXPECT_FALSE(fs::exists(dir_ / "r"));
}

TEST_F(ReportTest, APartialOrDamagedSweepStillGetsAReportListingWhatIsMissing) {
  const fs::path sweep = copy_of_sweep();
  // An interrupted sweep: no summary, one job never finished.
  fs::remove(sweep / "summary.json");
  fs::remove(sweep / "mujoco-rk4__paper__dt0.003" / "status.json");
  // Damage: a corrupt metrics.json, a truncated trajectory.csv.
  write_text(sweep / "mujoco-euler__paper__dt0.001" / "metrics.json", "{\"engine\": ");
  const fs::path traj = sweep / "ode-step__paper__dt0.001" / "trajectory.csv";
  const std::string text = read_text(traj);
  write_text(traj, text.substr(0, text.find('\n', text.size() / 2) + 1) + "0.1,0.2,0.3");

  const fs::path out = dir_ / "report";
  const Result r = report(sweep, out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string missing = Json::parse(read_text(out / "report.json"))["missing"].dump();
  EXPECT_NE(missing.find(
                "summary.json: cannot read (No such file or directory): the summary was rebuilt"),
            std::string::npos)
      << missing;
  EXPECT_NE(missing.find("mujoco:rk4 on paper at dt 0.003 s did not run"), std::string::npos)
      << missing;
  // The summary rebuilt from the folders marks both jobs damaged, naming the file.
  EXPECT_NE(missing.find("mujoco-euler__paper__dt0.001/metrics.json: is not JSON"),
            std::string::npos)
      << missing;
  EXPECT_NE(missing.find("ode-step__paper__dt0.001/trajectory.csv: is cut short"),
            std::string::npos)
      << missing;
  const std::string html = read_text(out / "index.html");
  EXPECT_NE(html.find("not run"), std::string::npos);
  EXPECT_NE(r.err.find("report: missing: "), std::string::npos);
}

TEST_F(ReportTest, ADamagedManifestIsNamedAndTheReportGoesOnWithoutIt) {
  const fs::path sweep = copy_of_sweep();
  Json manifest = Json::parse(read_text(sweep / "manifest.json"));
  manifest["inputs"]["dt"] = Json::array({1e-2, -1});
  write_text(sweep / "manifest.json", manifest.dump(2));
  const fs::path out = dir_ / "report";
  const Result r = report(sweep, out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string missing = Json::parse(read_text(out / "report.json"))["missing"].dump();
  EXPECT_NE(missing.find("manifest.json: inputs.dt[1] holds -1: must be a positive number (the "
                         "report goes on without it"),
            std::string::npos)
      << missing;
  // What only the manifest says is left out, never guessed.
  const std::string md = read_text(out / "README.md");
  EXPECT_EQ(md.find("| sweep date |"), std::string::npos);
  EXPECT_NE(md.find("| jobs |"), std::string::npos);
}

TEST_F(ReportTest, TextFromTheResultsIsEscaped) {
  const fs::path sweep = copy_of_sweep();
  const std::string nasty = "pa<b>\"&'|*_[x](y)";
  Json summary = Json::parse(read_text(sweep / "summary.json"));
  for (Json& row : summary) {
    row["scenario"] = nasty;
    if (row["variant"] == "implicit") row["engine"] = "<script>alert(1)</script>";
  }
  write_text(sweep / "summary.json", summary.dump(2));
  const fs::path out = dir_ / "report";
  const Result r = report(sweep, out);
  ASSERT_EQ(r.exit_code, 0) << r.err;  // the gnuplot scripts quote it too
  const std::string html = read_text(out / "index.html");
  EXPECT_EQ(html.find(nasty), std::string::npos);
  EXPECT_EQ(html.find("<script>"), std::string::npos);
  EXPECT_NE(html.find("pa&lt;b&gt;&quot;&amp;&#39;|*_[x](y)"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  const std::string md = read_text(out / "README.md");
  EXPECT_EQ(md.find(nasty), std::string::npos);
  EXPECT_NE(md.find("pa&lt;b&gt;\"&amp;'\\|\\*\\_\\[x\\](y)"), std::string::npos);
  EXPECT_EQ(md.find("<script>"), std::string::npos);
}

TEST_F(ReportTest, AReportReplacesTheOldOneWhole) {
  const fs::path out = dir_ / "report";
  ASSERT_EQ(report(sweep_, out).exit_code, 0);
  ASSERT_TRUE(fs::exists(out / "figures" / "work_precision.png"));
  ASSERT_EQ(report(sweep_, out, false).exit_code, 0);
  EXPECT_FALSE(fs::exists(out / "figures" / "work_precision.png"));  // no timings this time
  // Nothing left beside it.
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".report."), std::string::npos) << entry.path();
  }
}

}  // namespace
