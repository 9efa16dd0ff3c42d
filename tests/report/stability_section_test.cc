// The report's stability section (bench/report/sections_stability.cc) on a
// fixture results folder: every scenario searched is read (not a fixed
// list), dt_max is given in seconds and as omega_2 dt_max, the figure's y
// axis is logarithmic with the label in plain text, and a variant stable up
// to the search's cap is drawn as a bound apart from the measured points.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "bench/records/stability.h"
#include "bench/report/plot.h"
#include "bench/report/sections.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using namespace modalbench;
using namespace modalbench::report;

StabilityVariant variant(const std::string& name, const std::string& status, double dt_max,
                         double omega_2, double theory) {
  StabilityVariant v;
  v.variant = name;
  v.search.status = status;
  v.search.dt_max = dt_max;
  v.omega_dt_max = omega_2 * dt_max;
  v.theory = theory;
  v.ratio = omega_2 * dt_max / theory;
  return v;
}

void write_record(const fs::path& results, const std::string& scenario, double omega_2) {
  StabilityRecord s;
  s.scenario = scenario;
  s.duration = 10.0;
  s.dt = 1e-3;
  s.omega_2 = omega_2;
  s.growth_limit = 1.0 + 1e-4;
  s.amplitude_scale = 1.0;
  s.variants = {variant("fake:euler", "found", 2.5e-4, omega_2, 2.0 * 2.5e-4 * omega_2 / 2.0),
                variant("fake:implicit", "stable_at_cap", 0.1, omega_2, 2.0)};
  fs::create_directories(results / "stability" / scenario);
  write_json((results / "stability" / scenario / "stability.json").string(), to_json(s));
}

SummaryRow ok_job(const std::string& variant, const std::string& scenario, double dt) {
  SummaryRow r;
  r.engine = "fake";
  r.variant = variant;
  r.scenario = scenario;
  r.dt = dt;
  r.status = "ok";
  return r;
}

TEST(StabilitySectionTest, EveryScenarioSearchedOnALogAxisWithTheCapAsABound) {
  const fs::path dir = modalbench::testing::fresh_test_dir("modalbench-stability-section");
  const fs::path results = dir / "sweep";
  const fs::path out = dir / "report";
  for (const char* d : {"data", "plots", "figures"}) fs::create_directories(out / d);
  // mode1 and forced were outside the section's old fixed list.
  write_record(results, "mode1", 10.0);
  write_record(results, "forced", 20.0);
  Report r;
  r.results.dir = results.string();
  r.scenarios = {"paper", "mode1", "forced"};
  // The sweep ran fake:euler to the end at dt 0.01 on mode1, above its boundary.
  r.results.summary = {ok_job("euler", "mode1", 1e-2)};

  Document doc("t");
  Plotter plot(out.string(), "gnuplot");
  stability_section(doc, r, plot);

  const Block* table = nullptr;
  std::string text;
  for (const Block& b : doc.blocks()) {
    if (b.kind == Block::Kind::kTable) table = &b;
    text += b.text + "\n";
    for (const std::string& i : b.items) text += i + "\n";
  }
  ASSERT_NE(table, nullptr);
  ASSERT_EQ(table->table.header.size(), 3u);
  EXPECT_EQ(table->table.header[1].rfind("mode1:", 0), 0u) << table->table.header[1];
  EXPECT_EQ(table->table.header[2].rfind("forced:", 0), 0u) << table->table.header[2];
  ASSERT_EQ(table->table.rows.size(), 2u);
  // dt_max in seconds, omega_2 dt_max beside it: 2.5e-4 s times 10 rad/s.
  EXPECT_EQ(table->table.rows[0][1].text.rfind("2.50e-04 s (0.0025", 0), 0u)
      << table->table.rows[0][1].text;
  EXPECT_EQ(table->table.rows[1][1].text.rfind(">= 1.00e-01 s (1", 0), 0u)
      << table->table.rows[1][1].text;
  // The one sweep's scenario not searched is named, and the ok job above
  // the boundary is explained.
  EXPECT_NE(text.find("Not searched: paper"), std::string::npos) << text;
  EXPECT_NE(text.find("fake:euler on mode1 (dt_max 2.50e-04 s, ok at dt = 0.01 s)"),
            std::string::npos)
      << text;

  const std::string gp = modalbench::testing::read_text(out / "plots" / "stability.gp");
  EXPECT_NE(gp.find("set logscale y\n"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set ylabel 'omega_2 dt_max' noenhanced\n"), std::string::npos) << gp;
  const std::size_t label = gp.find("set ylabel");
  EXPECT_NE(gp.find("noenhanced", label), std::string::npos);
  EXPECT_LT(gp.find("noenhanced", label), gp.find('\n', label)) << gp;
  EXPECT_NE(gp.find("with vectors"), std::string::npos) << gp;

  // The cap is in a column of its own, never among the measured values.
  const std::string csv = modalbench::testing::read_text(out / "data" / "stability.csv");
  EXPECT_NE(csv.find("variant,index,scenario,omega_dt_max,omega_dt_cap,"), std::string::npos);
  EXPECT_NE(csv.find("fake:implicit,1,mode1,,1,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("fake:euler,0,mode1,0.0025,,"), std::string::npos) << csv;
  fs::remove_all(dir);
}

}  // namespace
