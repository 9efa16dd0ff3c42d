// The frequency response's library (bench/frf/): the harmonic fit, the damped
// modes and spans, the default grid, the --omega list, the peaks, and points
// measured on stand-in engines (core's own integrators behind the adapter
// interface, at their stage times), so that what frf measures is tested
// apart from any real engine.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Eigenvalues>

#include "bench/frf/frf.h"
#include "bench/run/run.h"
#include "core/error.h"
#include "core/integrators.h"
#include "core/modal.h"
#include "scenarios/scenario.h"
#include "tests/support.h"

namespace modalbench::frf {
namespace {

namespace fs = std::filesystem;
using modalbench::testing::fresh_test_dir;
using modalbench::testing::read_text;

// ---- stand-in engines ------------------------------------------------------

enum class Kind { kRk4, kEuler, kCrashAbove4, kHangAbove4 };

// One of core's steps, each step at its start time k dt.
class StandIn final : public Simulation {
 public:
  StandIn(const Parameters& p, double dt, Kind kind) : p_(p), dt_(dt), kind_(kind) {}
  void set_state(const State& state) override {
    const PlanarState s = planar_state(state);
    s_ = s;
    steps_ = 0;
  }
  void step() override {
    const double t = static_cast<double>(steps_) * dt_;
    if (kind_ == Kind::kCrashAbove4 && p_.Omega > 4.0) std::abort();
    if (kind_ == Kind::kHangAbove4 && p_.Omega > 4.0) {
      while (true) ::pause();
    }
    s_ =
        kind_ == Kind::kEuler ? semi_implicit_euler_step(p_, s_, dt_, t) : rk4_step(p_, s_, dt_, t);
    ++steps_;
  }
  State state() const override { return s_; }
  void engine_steps(std::int64_t n) override {
    for (std::int64_t i = 0; i < n; ++i) step();
  }
  double time() const override { return static_cast<double>(steps_) * dt_; }

 private:
  Parameters p_;
  double dt_;
  Kind kind_;
  PlanarState s_{};
  std::int64_t steps_ = 0;
};

template <Kind kKind>
BuildResult build(const Scenario& s, const Variant&, double dt, const EngineOptions&) {
  return {std::make_unique<StandIn>(s.parameters, dt, kKind), "", {}};
}
BuildResult refuse(const Scenario&, const Variant&, double, const EngineOptions&) {
  return {nullptr, "no such joint here", {}};
}

constexpr std::array<Variant, 1> kVariants{{{"v", "a stand-in", 4}}};
std::string stand_in_version() { return "stand-in"; }
const Engine kRk4{"core-rk4", "core's RK4 at stage times", kVariants, &build<Kind::kRk4>,
                  &stand_in_version};
const Engine kEuler{"core-euler", "core's semi-implicit Euler", kVariants, &build<Kind::kEuler>,
                    &stand_in_version};
const Engine kCrash{"crash", "aborts above 4 rad/s", kVariants, &build<Kind::kCrashAbove4>,
                    &stand_in_version};
const Engine kHang{"hang", "hangs above 4 rad/s", kVariants, &build<Kind::kHangAbove4>,
                   &stand_in_version};
const Engine kRefuse{"refuse", "refuses", kVariants, &refuse, &stand_in_version};

EngineVariant variant(const Engine& e) { return {&e, kVariants.data()}; }

// `forced` with a forcing small enough that the nonlinearity stays below
// 1e-6 of the response: F0 = 1e-3 N, theta about 4e-5 rad at 4.5 rad/s
// (4e-4 rad at the first resonance, where sin theta - theta is 3e-8 of it).
Scenario small_forced() {
  Scenario s = find_scenario("forced", std::vector<Override>{{"F0", "1e-3"}});
  return s;
}

double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }

// ---- the fit ---------------------------------------------------------------

TEST(FrfFitTest, RecoversAHarmonicWithAnOffsetOverAnyWindow) {
  const double omega = 2.7;
  std::vector<double> t, y;
  // 3.3 periods, not whole ones, starting anywhere: exact for a pure harmonic.
  for (int k = 0; k < 800; ++k) {
    t.push_back(11.0 + k * 3.3 * 2.0 * std::numbers::pi / omega / 800.0);
    y.push_back(0.25 + 1.5 * std::sin(omega * t.back() - 2.0));
  }
  const HarmonicFit f = fit_harmonic(t, y, omega);
  EXPECT_NEAR(f.offset, 0.25, 1e-12);
  EXPECT_NEAR(f.amplitude, 1.5, 1e-12);
  EXPECT_NEAR(f.phase, -2.0, 1e-12);
}

TEST(FrfFitTest, PhaseIsInTheHalfOpenIntervalAndZeroForNoSignal) {
  const double omega = 1.0;
  std::vector<double> t, y, zero;
  for (int k = 0; k < 100; ++k) {
    t.push_back(k * 0.1);
    y.push_back(-std::sin(omega * t.back()));  // phase pi, never -pi
    zero.push_back(0.0);
  }
  const HarmonicFit f = fit_harmonic(t, y, omega);
  EXPECT_NEAR(f.phase, std::numbers::pi, 1e-12);
  EXPECT_GT(f.phase, 0.0);
  EXPECT_EQ(fit_harmonic(t, zero, omega).amplitude, 0.0);
  EXPECT_EQ(fit_harmonic(t, zero, omega).phase, 0.0);
  EXPECT_THROW(fit_harmonic(std::span(t).first(2), std::span(y).first(2), omega),
               std::invalid_argument);
}

// ---- modes, spans, grid ------------------------------------------------------

// Independent numbers (numpy/scipy) for the paper's parameters with the 1 cm
// bob, c_theta = 0.1, c_x = 1: lambda = -0.08220526 +- 3.36254431 i and
// -0.07923355 +- 6.00951050 i.
TEST(FrfModesTest, DampedModesMatchIndependentEigenvalues) {
  const Parameters p = find_scenario("forced").parameters;
  const auto m = damped_modes(p);
  EXPECT_NEAR(m[0].omega, 3.36354901, 1e-8);
  EXPECT_NEAR(m[1].omega, 6.01003281, 1e-8);
  EXPECT_NEAR(m[0].zeta, 0.02444004, 1e-8);
  EXPECT_NEAR(m[1].zeta, 0.01318355, 1e-8);
  EXPECT_NEAR(m[0].decay_rate, 0.08220526, 1e-8);
  EXPECT_NEAR(m[1].decay_rate, 0.07923355, 1e-8);
  EXPECT_NEAR(slowest_decay_time(p), 1.0 / 0.07923355, 1e-6);

  Parameters undamped = p;
  undamped.c_theta = undamped.c_x = 0.0;
  EXPECT_TRUE(std::isinf(slowest_decay_time(undamped)));
}

TEST(FrfModesTest, AnOverdampedModeDecaysAtItsSlowerRoot) {
  Parameters p = find_scenario("forced").parameters;
  p.c_x = 1e3;  // the cart's mode: two real roots
  const auto m = damped_modes(p);
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  a.topRightCorner<2, 2>() = Eigen::Matrix2d::Identity();
  a.bottomLeftCorner<2, 2>() = -mass_matrix(p).inverse() * stiffness_matrix(p);
  a.bottomRightCorner<2, 2>() = -mass_matrix(p).inverse() * damping_matrix(p);
  double slowest = 1e300;
  const Eigen::EigenSolver<Eigen::Matrix4d> solver(a, false);
  const Eigen::Vector4cd lambda = solver.eigenvalues();
  for (Eigen::Index i = 0; i < 4; ++i) slowest = std::min(slowest, -lambda(i).real());
  EXPECT_NEAR(std::min(m[0].decay_rate, m[1].decay_rate), slowest, 1e-9 * slowest);
  EXPECT_TRUE(m[0].zeta >= 1.0 || m[1].zeta >= 1.0);
}

TEST(FrfSpansTest, SettleAndFitCoverDecayTimesAndWholePeriods) {
  const Parameters p = find_scenario("forced").parameters;
  const double tau = slowest_decay_time(p);
  for (double omega : {0.05, 1.7, 4.5, 9.0, 100.0}) {
    const Spans s = spans(p, omega);
    const double period = 2.0 * std::numbers::pi / omega;
    EXPECT_GE(s.settle, kSettleDecayTimes * tau);
    EXPECT_GE(s.settle, kSettlePeriods * period * (1 - 1e-15));
    EXPECT_GE(s.fit_periods, kFitPeriods);
    EXPECT_GE(s.fit, kFitDecayTimes * tau * (1 - 1e-12));
    EXPECT_LT(s.fit - period, std::max(kFitDecayTimes * tau, kFitPeriods * period));
    EXPECT_DOUBLE_EQ(s.fit, s.fit_periods * period);
  }
}

TEST(FrfGridTest, DefaultGridSpansBothModesAndIsDenserAtTheResonances) {
  const Parameters p = find_scenario("forced").parameters;
  const std::vector<double> g = default_grid(p);
  const ModalSolution undamped = solve_modes(p);
  ASSERT_GE(g.size(), 40u);
  EXPECT_EQ(g.front(), 0.5 * undamped.omega(0));
  EXPECT_EQ(g.back(), 1.5 * undamped.omega(1));
  EXPECT_TRUE(std::is_sorted(g.begin(), g.end()));
  EXPECT_EQ(std::adjacent_find(g.begin(), g.end()), g.end());
  // Within +-3 half-power bandwidths of each mode, at least kModePoints
  // points, spaced at most zeta omega (half a half-power bandwidth) apart,
  // under half the log-spaced points' spacing there.
  for (const DampedMode& m : damped_modes(p)) {
    const double band = 6.0 * m.zeta * m.omega;
    std::vector<double> near;
    for (double w : g) {
      if (std::abs(w - m.omega) <= band * (1 + 1e-12)) near.push_back(w);
    }
    EXPECT_GE(near.size(), static_cast<std::size_t>(kModePoints)) << m.omega;
    double widest = 0.0;
    for (std::size_t i = 1; i < near.size(); ++i) widest = std::max(widest, near[i] - near[i - 1]);
    const double log_step = m.omega * (std::pow(g.back() / g.front(), 1.0 / (kLogPoints - 1)) - 1);
    EXPECT_LE(widest, m.zeta * m.omega * (1 + 1e-9)) << m.omega;
    EXPECT_LT(widest, log_step / 2.0) << m.omega;
  }
}

TEST(FrfGridTest, OmegaListIsValidatedAndSorted) {
  EXPECT_EQ(parse_omega_list("6,1.5,3e0"), (std::vector<double>{1.5, 3.0, 6.0}));
  EXPECT_EQ(parse_omega_list("1e-3,1e4"), (std::vector<double>{1e-3, 1e4}));
  for (const char* bad :
       {"", "abc", "1,,2", "1,", "nan", "inf", "-1", "0", "1e-4", "2e4", "3,3", "1 2", "4.5x"}) {
    try {
      parse_omega_list(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--omega"), std::string::npos) << e.what();
    }
  }
}

// ---- peaks -------------------------------------------------------------------

TEST(FrfPeakTest, ExactPeaksAreTheMaximaOfTheReceptance) {
  const Parameters p = small_forced().parameters;
  const auto peaks = exact_peaks(p);
  const auto modes = damped_modes(p);
  for (std::size_t j = 0; j < 2; ++j) {
    ASSERT_TRUE(peaks[j].found);
    // A fine scan around it finds nothing higher, and the height is |H f| / F0 there.
    const double w0 = peaks[j].omega;
    EXPECT_NEAR(peaks[j].height, steady_state(p, w0).theta.amplitude / p.F0,
                1e-14 * peaks[j].height);
    for (int i = -200; i <= 200; ++i) {
      const double w = w0 * (1.0 + i * 1e-5);
      EXPECT_LE(steady_state(p, w).theta.amplitude / p.F0, peaks[j].height * (1 + 1e-13));
    }
    // Within a half-power bandwidth of the mode.
    EXPECT_LT(std::abs(w0 - modes[j].omega), 2.0 * modes[j].zeta * modes[j].omega);
  }
  // A peak per unit T0 when only T0 is given.
  Parameters torque = p;
  torque.F0 = 0.0;
  torque.T0 = 2e-3;
  const auto tp = exact_peaks(torque);
  ASSERT_TRUE(tp[0].found);
  EXPECT_NEAR(tp[0].height, steady_state(torque, tp[0].omega).theta.amplitude / 2e-3,
              1e-14 * tp[0].height);
}

TEST(FrfPeakTest, TheParabolaRecoversTheVertexOfAParabola) {
  const Parameters p = small_forced().parameters;
  const auto modes = damped_modes(p);
  std::vector<double> w, a;
  // log a a parabola in omega with its top at 1.01 omega_1 and at 0.995 omega_2
  for (double u : {0.9, 0.97, 1.0, 1.04, 1.1}) {
    for (std::size_t j = 0; j < 2; ++j) {
      const double top = modes[j].omega * (j == 0 ? 1.01 : 0.995);
      const double x = u * modes[j].omega;
      w.push_back(x);
      a.push_back(p.F0 * 3.0 * std::exp(-40.0 * (x - top) * (x - top)));
    }
  }
  std::vector<std::size_t> order(w.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](auto l, auto r) { return w[l] < w[r]; });
  std::vector<double> ws, as;
  for (auto i : order) {
    ws.push_back(w[i]);
    as.push_back(a[i]);
  }
  const auto peaks = sampled_peaks(p, ws, as);
  ASSERT_TRUE(peaks[0].found && peaks[1].found);
  EXPECT_NEAR(peaks[0].omega, modes[0].omega * 1.01, 1e-12);
  EXPECT_NEAR(peaks[1].omega, modes[1].omega * 0.995, 1e-12);
  EXPECT_NEAR(peaks[0].height, 3.0, 1e-12);
  EXPECT_NEAR(peaks[1].height, 3.0, 1e-12);
}

TEST(FrfPeakTest, APeakAtTheGridsEdgeOrBesideAMissingPointIsNotRefined) {
  const Parameters p = small_forced().parameters;
  const auto modes = damped_modes(p);
  const std::vector<double> w{modes[0].omega, 1.1 * modes[0].omega, 0.9 * modes[1].omega,
                              modes[1].omega, 1.1 * modes[1].omega};
  const std::vector<double> a{3.0, 2.0, 1.0, 4.0, std::nan("")};
  const auto peaks = sampled_peaks(p, w, a);
  EXPECT_FALSE(peaks[0].found);  // the first point of the grid
  EXPECT_FALSE(peaks[1].found);  // its right neighbour has no result
}

// The parabola in (omega, log amplitude) through the default grid's samples
// of the exact H: how far it is from Brent's maximum is the sampled peaks'
// own error, the same for every engine (measured, modes 1 and 2: 8.9e-4 and
// 2.4e-4 relative in frequency, 5.7e-4 and 3.5e-4 in height; bounded here
// at about twice the largest).
TEST(FrfPeakTest, SampledPeaksOfTheExactReceptanceOnTheDefaultGrid) {
  const Parameters p = small_forced().parameters;
  const std::vector<double> g = default_grid(p);
  std::vector<double> a;
  for (double w : g) a.push_back(steady_state(p, w).theta.amplitude);
  const auto sampled = sampled_peaks(p, g, a);
  const auto exact = exact_peaks(p);
  for (std::size_t j = 0; j < 2; ++j) {
    ASSERT_TRUE(sampled[j].found);
    const double shift = relative(sampled[j].omega, exact[j].omega);
    const double height = relative(sampled[j].height, exact[j].height);
    std::printf("mode %zu: sampled peak shift %.3g, height error %.3g\n", j + 1, shift, height);
    EXPECT_LT(shift, 2e-3);
    EXPECT_LT(height, 2e-3);
  }
}

// ---- points ------------------------------------------------------------------

// Core's RK4 at its stage times, dt 1e-3, started on the linear steady state:
// its fitted harmonic is H's to 1e-6 (RK4's own error is (omega dt)^4 / 120,
// 1e-11 here; the nonlinearity 3e-8), at several Omega including both
// resonances; the reference's the same.
TEST(FrfPointTest, CoreRk4AndTheReferenceMatchTheReceptance) {
  const Scenario s = small_forced();
  const auto modes = damped_modes(s.parameters);
  const auto peaks = exact_peaks(s.parameters);
  for (double omega :
       {1.7, peaks[0].omega, modes[0].omega * (1 + modes[0].zeta), 4.5, peaks[1].omega, 9.0}) {
    const Point pt = run_point(variant(kRk4), s, omega, 1e-3);
    ASSERT_EQ(pt.status, Status::kOk);
    const SteadyState lin = steady_state(at_omega(s, omega).parameters, omega);
    for (const Response& r : {pt.engine, pt.reference}) {
      EXPECT_LT(relative(r.theta.amplitude, lin.theta.amplitude), 1e-6) << omega;
      EXPECT_LT(relative(r.x.amplitude, lin.x.amplitude), 1e-6) << omega;
      EXPECT_LT(std::abs(r.theta.phase - lin.theta.phase), 1e-6) << omega;
      EXPECT_LT(std::abs(r.x.phase - lin.x.phase), 1e-6) << omega;
    }
  }
}

// At F0 = 1 N near the first resonance theta reaches 0.38 rad: the
// reference's response leaves H by the nonlinearity (a softening spring and
// pendulum), which the fit resolves: far more than at 1e-3 N, and of the
// order of theta^2.
TEST(FrfPointTest, TheReferenceShowsTheNonlinearityAtLargeForcing) {
  const Scenario s = find_scenario("forced");
  const double omega = exact_peaks(s.parameters)[0].omega;
  const Point pt = run_point(variant(kRk4), s, omega, 1e-3);
  const SteadyState lin = steady_state(at_omega(s, omega).parameters, omega);
  const double off = relative(pt.reference.theta.amplitude, lin.theta.amplitude);
  const double theta2 = lin.theta.amplitude * lin.theta.amplitude;
  EXPECT_GT(off, 1e-2 * theta2);
  EXPECT_LT(off, 10.0 * theta2);
  // RK4 and the reference agree with each other far better than with H.
  EXPECT_LT(relative(pt.engine.theta.amplitude, pt.reference.theta.amplitude), 1e-3 * off);
}

// Core's semi-implicit Euler (the damping explicit) is first order: the
// amplitude error it shows halves with dt, so the measurement sees the
// engine and not the settle span's remaining transient.
TEST(FrfPointTest, SemiImplicitEulersErrorIsFirstOrderInDt) {
  const Scenario s = small_forced();
  for (double omega : {4.5, exact_peaks(s.parameters)[1].omega}) {
    const SteadyState lin = steady_state(at_omega(s, omega).parameters, omega);
    std::array<double, 2> err{};
    for (std::size_t i = 0; i < 2; ++i) {
      const Point pt = run_point(variant(kEuler), s, omega, i == 0 ? 2e-3 : 1e-3);
      ASSERT_EQ(pt.status, Status::kOk);
      err[i] = relative(pt.engine.theta.amplitude, lin.theta.amplitude);
    }
    std::printf("Omega %.6g: Euler theta amplitude error %.3g (dt 2e-3), %.3g (dt 1e-3)\n", omega,
                err[0], err[1]);
    EXPECT_GT(err[1], 1e-5);  // well above RK4's, which matches H to 1e-6
    EXPECT_NEAR(err[0] / err[1], 2.0, 0.2) << omega;
  }
}

TEST(FrfPointTest, ARefusalIsARefusedError) {
  EXPECT_THROW(run_point(variant(kRefuse), small_forced(), 4.5, 1e-3), RefusedError);
}

// ---- the command, on the stand-ins ------------------------------------------------

Settings settings(const Engine& e, std::vector<double> omega, const fs::path& out,
                  std::size_t jobs) {
  Settings s;
  s.engine = variant(e);
  s.scenario = small_forced();
  s.scenario.dt = 1e-2;
  s.omega = std::move(omega);
  s.default_grid = false;
  s.jobs = jobs;
  s.out = out.string();
  return s;
}

TEST(FrfCommandTest, OneAndTwoJobsGiveTheSameFilesBitForBit) {
  const fs::path dir = fresh_test_dir("frf");
  const std::vector<double> grid{2.0, 3.3, 3.4, 4.5, 6.0, 7.0};
  ASSERT_EQ(run(settings(kEuler, grid, dir / "one", 1)), 0);
  ASSERT_EQ(run(settings(kEuler, grid, dir / "two", 2)), 0);
  for (const char* f : {"frf.csv", "frf.json"}) {
    const std::string a = read_text(dir / "one" / f);
    EXPECT_FALSE(a.empty());
    EXPECT_EQ(a, read_text(dir / "two" / f)) << f;
  }
  // No staging folder or logs left.
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 2u);
  EXPECT_FALSE(fs::exists(dir / "one" / "logs"));
  fs::remove_all(dir);
}

TEST(FrfCommandTest, ACrashedOrHungPointCostsThatPointOnly) {
  const fs::path dir = fresh_test_dir("frf");
  ASSERT_EQ(run(settings(kCrash, {3.0, 4.5, 3.5}, dir / "crash", 2)), 0);
  const std::string csv = read_text(dir / "crash" / "frf.csv");
  EXPECT_NE(csv.find(",ok\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("nan,crashed\n"), std::string::npos) << csv;

  Settings hang = settings(kHang, {3.0, 4.5}, dir / "hang", 2);
  hang.timeout = 1.0;
  ASSERT_EQ(run(hang), 0);
  const std::string h = read_text(dir / "hang" / "frf.csv");
  EXPECT_NE(h.find(",ok\n"), std::string::npos) << h;
  EXPECT_NE(h.find("nan,timed_out\n"), std::string::npos) << h;
  fs::remove_all(dir);
}

TEST(FrfCommandTest, ARefusedEngineWritesNothing) {
  const fs::path dir = fresh_test_dir("frf");
  EXPECT_THROW(run(settings(kRefuse, {4.5}, dir / "out", 1)), RefusedError);
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace modalbench::frf
