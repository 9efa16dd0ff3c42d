// Every registered variant declares the floating-point type its engine
// computes in, as the first word of its engine_info "precision", which the
// conformance suite's tolerances (tests/engines/precision.h), the timing
// binary's context and the report's precision section read.
#include <string>

#include <gtest/gtest.h>

#include "engines/registry.h"
#include "tests/engines/precision.h"
#include "tests/support.h"

namespace modalbench {
namespace {

TEST(PrecisionTest, EveryVariantDeclaresDoubleOrFloat) {
  const Scenario s = find_scenario("paper");
  for (const EngineVariant& ev : all_variants()) {
    const BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
    const std::string p = testing::info_value(b.info, "precision");
    EXPECT_TRUE(testing::parse_precision(p)) << ev.full_name() << ": precision '" << p << "'";
  }
}

TEST(PrecisionTest, TolerancesScaleWithTheTypesEpsilon) {
  EXPECT_EQ(testing::in_precision(1e-14, testing::Precision::kDouble), 1e-14);
  // 45 units of double's last place are 45 of float's: 5.4e-6.
  EXPECT_NEAR(testing::in_precision(1e-14, testing::Precision::kFloat), 5.37e-6, 1e-8);
  EXPECT_FALSE(testing::parse_precision("quad"));
  EXPECT_FALSE(testing::parse_precision(""));
  EXPECT_EQ(testing::parse_precision("float (4 bytes)"), testing::Precision::kFloat);
}

}  // namespace
}  // namespace modalbench
