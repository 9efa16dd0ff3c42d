// Tests the report's figures as a reader compares them: each engine has one
// colour and each variant one line style in every figure, no two series of
// one figure are drawn alike, the axes end where the data end, and the page
// stays short at a screen's width. The
// gnuplot scripts the report writes under plots/ are read back and parsed.
#include <unistd.h>
#include <cmath>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bench/report/plot.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using modalbench::report::Plotter;
using modalbench::report::SeriesStyle;
using modalbench::testing::read_text;
using Json = nlohmann::json;

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

// The value of the first `name="..."` attribute in `html`, or nullopt.
std::optional<std::string> attribute(const std::string& html, const std::string& name) {
  const std::string key = name + "=\"";
  const auto at = html.find(key);
  if (at == std::string::npos) return std::nullopt;
  const auto begin = at + key.size();
  return html.substr(begin, html.find('"', begin) - begin);
}

const fs::path kBench = fs::path(MODALBENCH_SOURCE_DIR) / "tests/report/data/report_bench.json";

// The page's height bound at 1400 px wide: a fixed part and a part per
// variant of the sweep (PageHeightAtAScreenWidthScalesWithTheVariants),
// chosen so that a main job's 21 variants come to 25,000 px.
constexpr double kPageFixedPx = 12600;
constexpr double kPagePerVariantPx = 590;

// One series of a plot command: its file (resolved for ''), the column it
// draws, its colour and dash type, its title ("" for notitle).
struct Series {
  std::string file, column, colour, dash, title, text;
};

// The commands of a gnuplot script, continuation lines joined.
std::vector<std::string> commands(const std::string& script) {
  std::vector<std::string> out;
  std::string current;
  std::size_t from = 0;
  while (from < script.size()) {
    auto nl = script.find('\n', from);
    if (nl == std::string::npos) nl = script.size();
    std::string line = script.substr(from, nl - from);
    from = nl + 1;
    if (!line.empty() && line.back() == '\\') {
      current += line.substr(0, line.size() - 1);
      continue;
    }
    out.push_back(current + line);
    current.clear();
  }
  return out;
}

// `text` split at the commas outside quotes and parentheses.
std::vector<std::string> top_level_split(const std::string& text) {
  std::vector<std::string> out(1);
  int depth = 0;
  bool quoted = false;
  for (char c : text) {
    if (c == '\'') quoted = !quoted;
    if (!quoted && c == '(') ++depth;
    if (!quoted && c == ')') --depth;
    if (!quoted && depth == 0 && c == ',') {
      out.emplace_back();
      continue;
    }
    out.back() += c;
  }
  return out;
}

std::string match(const std::string& text, const std::regex& re) {
  std::smatch m;
  return std::regex_search(text, m, re) ? m[1].str() : std::string();
}

// The series of one `plot` command.
std::vector<Series> series_of(const std::string& command) {
  static const std::regex file(R"(^\s*'([^']*)')"), column(R"(using\s+\S+?:'([^']+)')"),
      colour(R"(lc\s+(?:rgb\s+)?'([^']+)')"), variable(R"(lc\s+rgb\s+(variable))"),
      dash(R"(\bdt\s+(\([0-9,]+\)|[0-9]+))"), point(R"(\bpt\s+([0-9]+))"),
      points(R"(with\s+points)"), title(R"(title\s+'((?:[^']|'')*)')");
  std::vector<Series> out;
  std::string last_file;
  for (const std::string& item : top_level_split(command.substr(command.find("plot ") + 5))) {
    Series s;
    s.text = item;
    s.file = match(item, file);
    if (s.file.empty() && item.find("''") != std::string::npos) s.file = last_file;
    if (!s.file.empty()) last_file = s.file;
    s.column = match(item, column);
    s.colour = match(item, colour);
    if (s.colour.empty()) s.colour = match(item, variable);
    // A line's style is its dash type; points alone have none, their
    // point type instead.
    s.dash = match(item, dash);
    if (s.dash.empty()) s.dash = "1";
    if (std::regex_search(item, points)) s.dash = "points pt " + match(item, point);
    if (item.find("notitle") == std::string::npos) s.title = match(item, title);
    out.push_back(s);
  }
  return out;
}

// The variant a series draws: the variant id its data file starts with
// ("data/v01-mujoco-euler_errors.csv"), when it draws the variant's own
// values and not a reference's beside them.
std::string variant_of(const Series& s) {
  static const std::regex id(R"(^data/(v[0-9]+-[^_]+)_)");
  static const std::regex reference(R"(_ref$|_lin$|^linear_)");
  if (std::regex_search(s.column, reference)) return "";
  return match(s.file, id);
}

class FiguresTest : public ::testing::Test {
 protected:
  // A sweep of the report test's size (2 engines, 4 variants, 3 steps) and a
  // frequency response of one of them, shared by this suite's processes.
  static void SetUpTestSuite() {
    const fs::path shared = fs::path(MODALBENCH_TEST_ARTIFACTS) / "report-figures-sweep";
    ok_ = modalbench::testing::shared_artifacts(
        shared, MODALBENCH_CLI, "report/index.html", [](const fs::path& folder) {
          const std::string log = (folder / "log").string();
          const std::string sweep = fmt::format(
              "'{}' sweep --engines 'mujoco:*,ode:step' --scenarios paper --dt 1e-2,3e-3,1e-3 "
              "--duration 2 --jobs 2 --out '{}' >/dev/null 2>>'{}' </dev/null",
              MODALBENCH_CLI, (folder / "sweep").string(), log);
          const std::string frf = fmt::format(
              "'{}' frf --engine mujoco:rk4 --omega 3,3.36,3.42,4.5,6.0,6.1 --out '{}' "
              ">/dev/null 2>>'{}' </dev/null",
              MODALBENCH_CLI, (folder / "frf").string(), log);
          const std::string report = fmt::format(
              "'{}' report '{}' --bench '{}' --frf '{}' --out '{}' >/dev/null 2>>'{}' </dev/null",
              MODALBENCH_CLI, (folder / "sweep").string(), kBench.string(),
              (folder / "frf").string(), (folder / "report").string(), log);
          return std::system(sweep.c_str()) == 0 && std::system(frf.c_str()) == 0 &&
                 std::system(report.c_str()) == 0;
        });
    report_ = shared / "report";
    log_ = shared / "log";
  }

  void SetUp() override { ASSERT_TRUE(ok_) << read_text(log_); }

  // Every script's plot commands, by script name.
  static std::map<std::string, std::vector<std::vector<Series>>> plots() {
    std::map<std::string, std::vector<std::vector<Series>>> out;
    for (const auto& entry : fs::directory_iterator(report_ / "plots")) {
      if (entry.path().extension() != ".gp") continue;
      for (const std::string& c : commands(read_text(entry.path()))) {
        if (c.rfind("plot ", 0) == 0) out[entry.path().filename()].push_back(series_of(c));
      }
    }
    return out;
  }

  static inline bool ok_ = false;
  static inline fs::path report_, log_;
};

TEST_F(FiguresTest, NoTwoSeriesOfAFigureShareColourAndLineStyle) {
  const auto figures = plots();
  ASSERT_GE(figures.size(), 10u);
  for (const auto& [name, panels] : figures) {
    // Within one panel every series differs; across panels a style names
    // one series only (the references repeated in each panel keep theirs).
    std::map<std::pair<std::string, std::string>, std::set<std::string>> titles;
    for (const std::vector<Series>& panel : panels) {
      std::set<std::pair<std::string, std::string>> seen;
      for (const Series& s : panel) {
        if (s.text.find("NaN notitle") != std::string::npos) continue;  // an empty panel
        EXPECT_FALSE(s.colour.empty()) << name << ": a series in gnuplot's own colour: " << s.text;
        const std::pair<std::string, std::string> style{s.colour, s.dash};
        EXPECT_TRUE(seen.insert(style).second)
            << name << ": two series in " << s.colour << " dt " << s.dash << ": " << s.text;
        if (!s.title.empty()) titles[style].insert(s.title);
      }
    }
    for (const auto& [style, names] : titles) {
      EXPECT_EQ(names.size(), 1u) << name << ": " << style.first << " dt " << style.second
                                  << " draws " << fmt::format("{}", fmt::join(names, " and "));
    }
  }
}

TEST_F(FiguresTest, EachVariantLooksTheSameInEveryFigure) {
  std::map<std::string, std::set<std::pair<std::string, std::string>>> styles;
  std::map<std::string, std::set<std::string>> figures_of;
  for (const auto& [name, panels] : plots()) {
    for (const auto& panel : panels) {
      for (const Series& s : panel) {
        const std::string v = variant_of(s);
        if (v.empty()) continue;
        styles[v].insert({s.colour, s.dash});
        figures_of[v].insert(name);
      }
    }
  }
  ASSERT_EQ(styles.size(), 4u);  // mujoco's three variants and ode:step
  for (const auto& [v, s] : styles) {
    EXPECT_EQ(s.size(), 1u) << v << " is drawn in " << s.size() << " styles";
    // The paper's figures, errors, energy, convergence and work-precision.
    EXPECT_GE(figures_of[v].size(), 5u) << v;
  }
  // One colour per engine: MuJoCo's variants share theirs, ODE has another.
  const std::string mujoco = styles.begin()->second.begin()->first;
  const std::string ode = styles.rbegin()->second.begin()->first;
  EXPECT_NE(mujoco, ode);
  for (const auto& [v, s] : styles) {
    EXPECT_EQ(s.begin()->first, v.find("mujoco") != std::string::npos ? mujoco : ode) << v;
  }
  // The frequency response's variant (mujoco:rk4) in its own style too.
  bool bode = false;
  const auto figures = plots();
  ASSERT_EQ(figures.count("bode-phase.gp"), 1u);
  ASSERT_EQ(styles.count("v02-mujoco-rk4"), 1u);
  for (const auto& panel : figures.at("bode-phase.gp")) {
    for (const Series& s : panel) {
      if (s.title.rfind("mujoco:rk4", 0) != 0) continue;
      bode = true;
      EXPECT_EQ(*styles["v02-mujoco-rk4"].begin(), std::make_pair(s.colour, s.dash));
    }
  }
  EXPECT_TRUE(bode);
}

TEST_F(FiguresTest, AxesEndWhereTheDataEnd) {
  // The sweep's steps run from 1e-3 to 1e-2 s: the convergence axis ends
  // near them, not at the next decades (1e-4 and 0.1).
  const std::string script = read_text(report_ / "plots" / "convergence.gp");
  static const std::regex range(R"(set xrange \[([^:\]]+):([^\]]+)\])");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(script, m, range)) << script;
  const double lo = std::stod(m[1].str()), hi = std::stod(m[2].str());
  EXPECT_GT(lo, 5e-4);
  EXPECT_LT(lo, 1e-3);
  EXPECT_GT(hi, 1e-2);
  EXPECT_LT(hi, 2e-2);
  // One range for every engine's panel: the figure sets it once.
  EXPECT_EQ(std::distance(std::sregex_iterator(script.begin(), script.end(), range),
                          std::sregex_iterator()),
            1);
}

TEST_F(FiguresTest, BodePlotsDrawDifferencesWithThePhaseUnwrapped) {
  const std::string csv = read_text(report_ / "data" / "frf-1-mujoco-rk4.csv");
  ASSERT_EQ(csv.rfind("omega,db,dphase,db_ref,dphase_ref\n", 0), 0u) << csv.substr(0, 200);
  // The phase difference of a converged integrator is small, never a
  // wrapped jump of 2 pi between neighbouring frequencies.
  std::vector<double> phase;
  std::size_t from = csv.find('\n') + 1;
  while (from < csv.size()) {
    const std::size_t nl = csv.find('\n', from);
    const std::string row = csv.substr(from, nl - from);
    from = nl + 1;
    const auto c1 = row.find(','), c2 = row.find(',', c1 + 1), c3 = row.find(',', c2 + 1);
    const std::string cell = row.substr(c2 + 1, c3 - c2 - 1);
    if (!cell.empty()) phase.push_back(std::stod(cell));
  }
  ASSERT_GE(phase.size(), 5u);
  for (std::size_t k = 1; k < phase.size(); ++k) {
    EXPECT_LT(std::abs(phase[k] - phase[k - 1]), 3.14159) << k;
  }
}

// The page's height at 1400 px wide, and its tables within the width. The
// bound is per variant of the sweep, so that it scales to a main job's: see
// docs/reports.md (Figures) for what it allows there.
TEST_F(FiguresTest, PageHeightAtAScreenWidthScalesWithTheVariants) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("modalbench-height-{}", ::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "report";
  fs::copy(report_, out, fs::copy_options::recursive);
  const std::string checker = R"(<script>
window.addEventListener('load', () => {
  const wide = [];
  for (const t of document.querySelectorAll('div.table'))
    if (t.scrollWidth > t.clientWidth + 1) wide.push(t.querySelector('caption').innerText.slice(0, 60));
  document.body.setAttribute('data-height', String(document.documentElement.scrollHeight));
  document.body.setAttribute('data-page-width', String(document.documentElement.scrollWidth));
  document.body.setAttribute('data-wide', wide.join(' | '));
});
</script>)";
  std::string page = read_text(out / "index.html");
  page.insert(page.rfind("</body>"), checker);
  write_text(out / "height.html", page);
  const std::string dump = (dir / "dom.html").string();
  const std::string command = fmt::format(
      "'{}' --headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking "
      "--disable-component-update --disable-sync --user-data-dir='{}' "
      "--virtual-time-budget=10000 --window-size=1400,900 --dump-dom 'file://{}' >'{}' 2>'{}'",
      MODALBENCH_CHROMIUM, (dir / "chromium-profile").string(), (out / "height.html").string(),
      dump, (dir / "chromium.log").string());
  ASSERT_EQ(std::system(command.c_str()), 0) << read_text(dir / "chromium.log");
  const std::string dom = read_text(dump);
  const std::optional<std::string> height = attribute(dom, "data-height");
  const std::optional<std::string> width = attribute(dom, "data-page-width");
  const std::optional<std::string> wide = attribute(dom, "data-wide");
  ASSERT_TRUE(height && width && wide) << dom.substr(0, 500);
  std::set<std::string> names;
  for (const Json& row : Json::parse(read_text(report_.parent_path() / "sweep" / "summary.json"))) {
    names.insert(row["engine"].get<std::string>() + ":" + row["variant"].get<std::string>());
  }
  const std::size_t variants = names.size();
  ASSERT_EQ(variants, 4u);  // the fixture: MuJoCo's three variants and ode:step
  // A page of fixed sections plus a share per variant (its row of the
  // paper's figures, its rows of the tables and its lines in the text).
  const double bound = kPageFixedPx + kPagePerVariantPx * static_cast<double>(variants);
  EXPECT_LT(std::stod(*height), bound) << "page height at 1400 px wide";
  EXPECT_LE(std::stod(*width), 1400.0);  // nothing wider than the window
  EXPECT_EQ(*wide, "") << "tables wider than the page";
  fs::remove_all(dir);
}

TEST(SeriesStyles, DistinctForManyEnginesAndVariantsAndStable) {
  Plotter plot("unused", "unused");
  std::set<std::pair<std::string, std::string>> seen;
  std::set<std::string> colours;
  for (int e = 0; e < 30; ++e) {
    for (int v = 0; v < 12; ++v) {
      const SeriesStyle s = plot.style(fmt::format("engine{}", e), fmt::format("variant{}", v));
      EXPECT_TRUE(seen.insert({s.colour, s.dash}).second) << e << " " << v;
      if (e < 12) colours.insert(s.colour);
    }
  }
  EXPECT_EQ(colours.size(), 12u);  // the first twelve engines each a colour of their own
  const SeriesStyle again = plot.style("engine3", "variant5");
  const SeriesStyle first = plot.style("engine3", "variant5");
  EXPECT_EQ(again.gnuplot(), first.gnuplot());
  EXPECT_EQ(plot.colour("engine3"), first.colour);
}

TEST(SeriesStyles, LogRangeEndsNearTheData) {
  const auto [lo, hi] = modalbench::report::log_range(1e-3, 1e-2);
  EXPECT_GT(lo, 8e-4);
  EXPECT_LT(lo, 1e-3);
  EXPECT_GT(hi, 1e-2);
  EXPECT_LT(hi, 1.2e-2);
}

}  // namespace
