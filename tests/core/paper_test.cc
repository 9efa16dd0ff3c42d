// Tests core/paper: the paper's printed numbers agree with the model at their
// printed precision exactly where docs/model.md lists no erratum.
#include "core/paper.h"

#include <numbers>
#include <set>
#include <string>

#include <gtest/gtest.h>

namespace modalbench {
namespace {

const PlanarState kPaperStart{5 * std::numbers::pi / 180.0, 0.02, 0.0, 0.0};

TEST(PaperTest, PrintedValuesAgreeExceptTheErrata) {
  const auto values = compare_with_paper(linear_response(Parameters{}, kPaperStart));
  ASSERT_EQ(values.size(), 21u);
  std::set<int> errata_seen;
  for (const PrintedValue& v : values) {
    EXPECT_EQ(v.agrees(), v.erratum == 0)
        << v.quantity << " (" << v.where << "): printed " << v.printed << ", computed "
        << v.computed << ", erratum " << v.erratum;
    if (v.erratum != 0) errata_seen.insert(v.erratum);
  }
  // Erratum 4 (a subscript in eq. 15) has no number to compare.
  EXPECT_EQ(errata_seen, (std::set<int>{1, 2, 3, 5}));
}

// The corrections docs/model.md states, value by value.
TEST(PaperTest, ErrataCorrections) {
  const ModalResponse r = linear_response(Parameters{}, kPaperStart);
  const ModalSolution& m = r.modes;
  // 1: 3.364 and 6.011 are rad/s; in Hz they are 0.535 and 0.957.
  EXPECT_NEAR(m.omega(0), 3.364, 5e-4);
  EXPECT_NEAR(m.omega(1), 6.011, 5e-4);
  EXPECT_NEAR(m.frequency_hz(0), 0.535, 5e-4);
  EXPECT_NEAR(m.frequency_hz(1), 0.957, 5e-4);
  // 2: the amplitudes are 0.0440 and 0.0433 rad.
  EXPECT_NEAR(r.amplitude(0), 0.0440, 5e-5);
  EXPECT_NEAR(r.amplitude(1), 0.0433, 5e-5);
  // 3: lambda_1 is 11.314.
  EXPECT_NEAR(m.eigenvalues(0), 11.314, 5e-4);
  // 5: thetadot mode 2 is 0.2600, xdot mode 1 is 0.0922.
  const ModalResponse::Terms t = r.terms();
  EXPECT_NEAR(t.sin(2, 1), -0.2600, 5e-5);
  EXPECT_NEAR(t.sin(3, 0), -0.0922, 5e-5);
}

TEST(PaperTest, FiveErrataNumberedInOrder) {
  const auto errata = paper_errata();
  ASSERT_EQ(errata.size(), 5u);
  for (std::size_t i = 0; i < errata.size(); ++i) {
    EXPECT_EQ(errata[i].number, static_cast<int>(i) + 1);
    EXPECT_FALSE(errata[i].text.empty());
  }
}

TEST(PaperTest, ConfigurationIsThePapersWhateverTheBob) {
  Parameters p;
  EXPECT_TRUE(is_paper_configuration(p, kPaperStart));
  p.bob_radius = 0.01;
  EXPECT_TRUE(is_paper_configuration(p, kPaperStart));
  p.k = 200.0;
  EXPECT_FALSE(is_paper_configuration(p, kPaperStart));
  PlanarState moving = kPaperStart;
  moving.xdot = 0.1;
  EXPECT_FALSE(is_paper_configuration(Parameters{}, moving));
}

TEST(PaperTest, AgreesIsHalfAUnitInTheLastPlace) {
  PrintedValue v{"q", "eq. 0", "m", 0.623, 3, 0.6234999, 0, ""};
  EXPECT_TRUE(v.agrees());
  v.computed = 0.62351;
  EXPECT_FALSE(v.agrees());
  v.computed = 0.62249;
  EXPECT_FALSE(v.agrees());
}

}  // namespace
}  // namespace modalbench
