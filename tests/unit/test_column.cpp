// The column's observables and references, and connected sets on synthetic particle sets.
// References: Rayleigh's inviscid growth rate at x = 0.697 is 0.3433 sqrt(gamma/(rho R^3))
// (METHOD-NOTES); a fit of eps0 cosh(omega t) must recover omega from exact data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "solver/core/clusters.hpp"
#include "solver/kinds/column.hpp"
#include "tests/unit/lattice.hpp"
#include "solver/io/scene.hpp"
#include "solver/kinds/series_analysis.hpp"

using namespace jetsph;

TEST(Column, RayleighGrowthRateAtTheFastestWavenumber) {
  const double gamma = 0.0728, rho = 999.4, R = 1.5e-3;
  const double scale = std::sqrt(gamma / (rho * R * R * R));
  EXPECT_NEAR(Column::rayleigh_growth_rate(0.697, gamma, rho, R) / scale, 0.3433, 0.0005);
  EXPECT_EQ(Column::rayleigh_growth_rate(1.2, gamma, rho, R), 0.0);  // stable above x = 1
  // 0.697 is the maximum: neighbours grow slower.
  EXPECT_LT(Column::rayleigh_growth_rate(0.6, gamma, rho, R), Column::rayleigh_growth_rate(0.697, gamma, rho, R));
  EXPECT_LT(Column::rayleigh_growth_rate(0.8, gamma, rho, R), Column::rayleigh_growth_rate(0.697, gamma, rho, R));
}

TEST(Column, SinuousModeFrequency) {
  // m = 1: Omega^2 = gamma/(rho R^3) x^3 I1'(x)/I1(x). Reference values from scipy.special
  // (iv, ivp): Omega / sqrt(gamma/(rho R^3)) = 1.389191 at x = 1.2; long waves Omega -> x sqrt(..).
  const double gamma = 0.0728, rho = 999.4, R = 1.5e-3;
  const double scale = std::sqrt(gamma / (rho * R * R * R));
  EXPECT_NEAR(Column::sinuous_frequency(1.2, gamma, rho, R) / scale, 1.389191, 1e-5);
  EXPECT_NEAR(Column::sinuous_frequency(0.01, gamma, rho, R) / scale, 0.0100001, 1e-7);
  EXPECT_EQ(Column::sinuous_frequency(0.0, gamma, rho, R), 0.0);
}

TEST(Column, SinuousDisplacementOfAShiftedAxis) {
  // Particles on the axis displaced by a R cos kz: 2 <x cos kz> / R = a exactly for an even
  // sampling of one wavelength.
  State s;
  const double R = 1e-3, k = 2 * std::numbers::pi / 8e-3, a = 0.1;
  for (int i = 0; i < 64; ++i) {
    const double z = 8e-3 * i / 64;
    s.fluid.add(Vec3(a * R * std::cos(k * z), 0, z), Vec3::Zero(), static_cast<std::uint64_t>(i));
  }
  EXPECT_NEAR(Column::displacement_of(s, k, R), a, 1e-12);
}

TEST(Column, CoshFitRecoversTheGrowthRate) {
  std::vector<double> t, eps;
  for (int i = 0; i <= 40; ++i) {
    t.push_back(1e-3 * i);
    eps.push_back(0.02 * std::cosh(50.8 * t.back()));
  }
  EXPECT_NEAR(Column::fit_growth(t, eps, 0.02), 50.8, 1e-4);
}

TEST(Column, LinearPhaseSkipsTheStartUpDipAndStopsAtBreakup) {
  // Synthetic eps(t): a start-up dip from 0.02 to 0.013 over 20 ms, then 0.013 exp(50.8 (t - 0.02));
  // breakup at 0.07 s. The slope of ln eps over the linear phase must be 50.8 1/s (1e-6 relative),
  // and the window must start after the dip and end before eps = 0.2 and before breakup.
  std::vector<double> t, eps;
  for (int i = 0; i <= 80; ++i) {
    const double ti = 1e-3 * i;
    t.push_back(ti);
    eps.push_back(ti < 0.02 ? 0.02 - 0.35 * ti : 0.013 * std::exp(50.8 * (ti - 0.02)));
  }
  const auto phase = Column::linear_growth(t, eps, 0.07);
  EXPECT_NEAR(phase.omega, 50.8, 50.8e-6);
  EXPECT_GT(phase.t_from, 0.02);
  EXPECT_LE(0.013 * std::exp(50.8 * (phase.t_to - 0.02)), Column::kLinearLimit);
  EXPECT_LT(phase.t_to, 0.07);
  EXPECT_GE(phase.observations, 3u);
  EXPECT_EQ(Column::linear_growth({0.0, 0.001}, {0.02, 0.021}, -1).omega, 0.0) << "too few observations";
}

TEST(Column, AmplitudeOfABuiltColumn) {
  const std::string text = R"(
[scene]
kind = "column"
end_time = 0.01
[fluid]
density = 1000.0
kinematic_viscosity = 1e-6
surface_tension = 0.07
[particles]
diameter = 0.1e-3
arrangement = "lattice"   # the eigenmode's displacement of the lattice (a relaxed column: seconds)
[column]
radius = 1.0e-3
wavenumber = 0.6
amplitude = 0.1
[effects.surface_tension]
)";
  const Scene scene = Scene::parse(text, "column.toml");
  State s = test::empty_state(0.1e-3);
  Column column;
  column.build(scene, s);
  // The eigenmode's displacement gives the Fourier mode eps to first order (2 eps^2 = 0.02 here).
  EXPECT_NEAR(Column::amplitude_of(s, column.k()), 0.1, 0.01);
  EXPECT_NEAR(column.k() * 1e-3, 0.6, 0.01);  // wavelength rounded to particles
}

TEST(Column, VaricoseDisplacementIsTheEigenmode) {
  // xi = grad(I0(kr) cos kz) scaled to eps R at r = R: radial eps R cos kz on the surface, and
  // divergence-free (Laplace's equation), checked by central differences to 1e-6 of eps k R.
  const double k = 600.0, R = 1e-3, eps = 0.05;
  for (const double z : {0.0, 1e-3, 2.5e-3}) {
    const Vec3 on_surface(R * std::cos(0.3), R * std::sin(0.3), z);
    const Vec3 xi = Column::varicose_displacement(on_surface, k, R, eps);
    const Vec3 radial(std::cos(0.3), std::sin(0.3), 0);
    EXPECT_NEAR(xi.dot(radial), eps * R * std::cos(k * z), 1e-15);
  }
  const double h = 1e-7;
  for (const Vec3& x : {Vec3(0.3e-3, 0.1e-3, 0.4e-3), Vec3(-0.7e-3, 0.5e-3, 1.9e-3), Vec3(0, 0, 0.2e-3)}) {
    double div = 0;
    for (int a = 0; a < 3; ++a) {
      Vec3 e = Vec3::Zero();
      e[a] = h;
      div += (Column::varicose_displacement(x + e, k, R, eps)[a] - Column::varicose_displacement(x - e, k, R, eps)[a]) / (2 * h);
    }
    EXPECT_NEAR(div, 0.0, 1e-6 * eps * k * R);
  }
}

namespace {
std::size_t count_sets(State& s) {
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  return find_clusters(s, nb, kClusterLink * s.d0).sizes.size();
}
State periodic_rod(int length, std::vector<int> gaps) {  // 3x3 rod along z, layers removed at gaps
  State s = test::empty_state();
  s.box.periodic = {false, false, true};
  s.box.length = Vec3(0, 0, length * s.d0);
  for (int k = 0; k < length; ++k) {
    if (std::find(gaps.begin(), gaps.end(), k) != gaps.end()) continue;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s.fluid.add(s.d0 * Vec3(i, j, k + 0.5), Vec3::Zero(), s.next_id++);
  }
  return s;
}
State two_drops(double gap) {  // two 3x3x3 blocks along x with a gap between their faces
  State s = test::empty_state();
  for (int b = 0; b < 2; ++b)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          s.fluid.add(s.d0 * Vec3(i + b * (2 + gap), j, k), Vec3::Zero(), s.next_id++);
  return s;
}
}  // namespace

TEST(Clusters, PeriodicColumnWithGaps) {
  State whole = periodic_rod(12, {});
  EXPECT_EQ(count_sets(whole), 1u);
  State one_gap = periodic_rod(12, {5, 6});  // periodic: still one piece
  EXPECT_EQ(count_sets(one_gap), 1u);
  State two_gaps = periodic_rod(12, {2, 3, 8, 9});
  EXPECT_EQ(count_sets(two_gaps), 2u);
}

TEST(Clusters, TouchingAndSeparatedDrops) {
  State touching = two_drops(1.0);  // faces 1 d0 apart: linked (< 1.5 d0)
  EXPECT_EQ(count_sets(touching), 1u);
  State apart = two_drops(2.0);     // 2 d0 apart: two drops
  EXPECT_EQ(count_sets(apart), 2u);
  State single = test::empty_state();
  single.fluid.add(Vec3::Zero(), Vec3::Zero(), 0);
  EXPECT_EQ(count_sets(single), 1u);
}

TEST(SeriesAnalysis, ExtremaIgnoreNoiseAndGiveThePeriod) {
  // A damped cosine of period 8.2 ms with +-3 % noise sampled every 0.1 ms: without hysteresis
  // the noise makes dozens of extrema; with it, one per half period.
  std::vector<double> t, y;
  unsigned state = 12345;
  for (int i = 0; i <= 250; ++i) {
    state = state * 1103515245u + 12345u;
    const double noise = 0.03 * ((state >> 16) % 1000 / 500.0 - 1.0);
    t.push_back(1e-4 * i);
    y.push_back(std::exp(-5 * t.back()) * std::cos(2 * M_PI * t.back() / 8.2e-3) + noise);
  }
  const auto ext = extrema(t, y, 0.25);
  ASSERT_EQ(ext.size(), 6u);  // t = 0 is a start, not an extremum: 4.1, 8.2, ..., 24.6 ms
  const double period = 2 * (ext.back().t - ext.front().t) / static_cast<double>(ext.size() - 1);
  EXPECT_NEAR(period, 8.2e-3, 0.02 * 8.2e-3);
  for (std::size_t k = 1; k < ext.size(); ++k) EXPECT_NE(ext[k].maximum, ext[k - 1].maximum);
}

TEST(SeriesAnalysis, OscillationGivesPeriodAndDecayOfADampedCosine) {
  // y = exp(-beta t) cos(2 pi t / T), T = 30 ms, beta = 15 1/s, sampled every 0.1 ms, no noise:
  // the extrema give T and beta, and the decay per period 1 - exp(-beta T) = 0.3624 (to 1 %).
  const double T = 30e-3, beta = 15;
  std::vector<double> t, y;
  for (int i = 0; i <= 1000; ++i) {
    t.push_back(1e-4 * i);
    y.push_back(std::exp(-beta * t.back()) * std::cos(2 * std::numbers::pi * t.back() / T));
  }
  const Oscillation o = oscillation(extrema(t, y, 0.05));
  ASSERT_TRUE(o.has_decay());
  EXPECT_NEAR(o.period, T, 0.005 * T);
  EXPECT_NEAR(o.decay_rate, beta, 0.01 * beta);
  EXPECT_NEAR(o.decay_per_period, 1 - std::exp(-beta * T), 0.01 * (1 - std::exp(-beta * T)));
  EXPECT_FALSE(oscillation({}).has_period());
}
