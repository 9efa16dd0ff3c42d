// The report's numerical damping (bench/report/sections_damping.cc and the
// frequencies table of sections.cc) on a fixture report: the columns are
// the engine's damping ratio minus the reference's, signed so that positive
// damps more, and a difference within the estimator's resolution reads
// "below resolution".
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bench/report/plot.h"
#include "bench/report/sections.h"
#include "tests/support.h"

namespace {

namespace fs = std::filesystem;
using modalbench::SummaryRow;
using namespace modalbench::report;

constexpr double kExact1 = 0.0244, kExact2 = 0.0132;
// The estimator's error on the reference: 1e-6 on mode 1, 4e-7 on mode 2,
// so that the resolution is 1e-6.
constexpr double kReference1 = kExact1 + 1e-6, kReference2 = kExact2 + 4e-7;

SummaryRow row(const std::string& variant, const std::string& scenario, double dt, double measured1,
               double measured2) {
  SummaryRow r;
  r.engine = "fake";
  r.variant = variant;
  r.scenario = scenario;
  r.dt = dt;
  r.status = "ok";
  SummaryRow::Measured m;
  m.exact_zeta = {kExact1, kExact2};
  m.reference_zeta = {kReference1, kReference2};
  m.measured_zeta = {measured1, measured2};
  r.measured = m;
  return r;
}

// Two variants on damped at two steps: "damps" adds 3e-5 and 2e-6 (above the
// resolution), "exact" differs from the reference by 1e-13 (below it).
Report fixture() {
  Report r;
  r.scenario = "damped";
  r.dt = 1e-3;
  r.dts = {1e-3, 1e-2};
  r.scenarios = {"damped"};
  r.results.summary = {
      row("damps", "damped", 1e-3, kReference1 + 3e-5, kReference2 + 2e-6),
      row("damps", "damped", 1e-2, kReference1 - 4e-5, kReference2 - 1e-7),
      row("exact", "damped", 1e-3, kReference1 + 1e-13, kReference2 - 1e-13),
      row("exact", "damped", 1e-2, kReference1 + 1e-13, kReference2 - 1e-13),
  };
  for (const char* name : {"damps", "exact"}) {
    VariantData v;
    v.engine = "fake";
    v.variant = name;
    v.full = std::string("fake:") + name;
    v.id = std::string("fake-") + name;
    v.status = "ok";
    for (const SummaryRow& s : r.results.summary) {
      if (s.variant == name && s.dt == r.dt) v.row = &s;
    }
    modalbench::JobMetrics m;
    m.measured_omega = {1.0, 2.0};
    m.reference_omega = {1.0, 2.0};
    m.omega = {1.0, 2.0};
    v.metrics = m;
    r.variants.push_back(std::move(v));
  }
  return r;
}

const Block* table_with(const Document& doc, const std::string& caption_part) {
  for (const Block& b : doc.blocks()) {
    if (b.kind == Block::Kind::kTable && b.text.find(caption_part) != std::string::npos) return &b;
  }
  return nullptr;
}

std::size_t column(const Table& t, const std::string& header_part) {
  for (std::size_t i = 0; i < t.header.size(); ++i) {
    if (t.header[i].find(header_part) != std::string::npos) return i;
  }
  return t.header.size();
}

TEST(DampingSectionTest, ResolutionIsTheEstimatorsErrorOnTheReference) {
  const Report r = fixture();
  std::vector<const SummaryRow*> rows;
  for (const SummaryRow& s : r.results.summary) rows.push_back(&s);
  EXPECT_NEAR(damping_resolution(rows), 1e-6, 1e-12);
  EXPECT_NEAR(numerical_damping(r.results.summary[0], 0), 3e-5, 1e-12);
  EXPECT_NEAR(numerical_damping(r.results.summary[1], 0), -4e-5, 1e-12);
  EXPECT_EQ(damping_cell(3e-5, 1e-6).text, "+3.00e-05");
  EXPECT_EQ(damping_cell(-4e-5, 1e-6).text, "-4.00e-05");
  EXPECT_EQ(damping_cell(1e-13, 1e-6).text, "below resolution");
  EXPECT_EQ(damping_cell(-1e-6, 1e-6).text, "below resolution");
}

TEST(DampingSectionTest, DampedTableShowsDifferencesFromTheReference) {
  const fs::path dir = modalbench::testing::fresh_test_dir("modalbench-damping-section");
  for (const char* d : {"data", "plots", "figures"}) fs::create_directories(dir / d);
  const Report r = fixture();
  Document doc("t");
  Plotter plot(dir.string(), "gnuplot");
  damping_section(doc, r, plot);
  const Block* b = table_with(doc, "Numerical damping on damped");
  ASSERT_NE(b, nullptr);
  ASSERT_EQ(b->table.rows.size(), 2u);
  const std::size_t fine = column(b->table, "dt 0.001 s");
  const std::size_t coarse = column(b->table, "dt 0.01 s");
  ASSERT_LT(fine, b->table.header.size());
  ASSERT_LT(coarse, b->table.header.size());
  // Positive damps more; mode 2 of the coarse step is within the resolution.
  EXPECT_EQ(b->table.rows[0][fine].text, "+3.00e-05, +2.00e-06");
  EXPECT_EQ(b->table.rows[0][coarse].text, "-4.00e-05, below resolution");
  EXPECT_EQ(b->table.rows[1][fine].text, "below resolution, below resolution");
  // No finding names the variant whose differences are all below resolution.
  for (const Block& blk : doc.blocks()) {
    if (blk.kind != Block::Kind::kList) continue;
    for (const std::string& item : blk.items) {
      EXPECT_EQ(item.find("fake:exact"), std::string::npos) << item;
    }
  }
  fs::remove_all(dir);
}

TEST(DampingSectionTest, FrequenciesTableShowsDifferencesNotGrowthRates) {
  const Report r = fixture();
  Document doc("t");
  tables_section(doc, r);
  const Block* b = table_with(doc, "Measured natural frequencies");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(column(b->table, "growth"), b->table.header.size());
  const std::size_t m1 = column(b->table, "numerical damping 1");
  const std::size_t m2 = column(b->table, "numerical damping 2");
  ASSERT_LT(m1, b->table.header.size());
  ASSERT_LT(m2, b->table.header.size());
  ASSERT_EQ(b->table.rows.size(), 2u);
  EXPECT_EQ(b->table.rows[0][m1].text, "+3.00e-05");
  EXPECT_EQ(b->table.rows[0][m2].text, "+2.00e-06");
  EXPECT_EQ(b->table.rows[1][m1].text, "below resolution");
  EXPECT_EQ(b->table.rows[1][m2].text, "below resolution");
}

}  // namespace
