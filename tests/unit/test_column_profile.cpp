// The jet column's profile (solver/kinds/jet/column_profile.hpp) on constructed observations whose
// answer is known: a column of radius R carrying a growing varicose wave,
//   r(z) = R + A(z) cos(kappa z - phi),  A(z) = delta0 exp(k z)  (z the depth below the exit),
// filled with particles placed at random in the cells of a lattice (the disorder the pressure method's
// jets have), observed at 32 phases phi = 2 pi o / 32, its axis offset by a known amount per
// observation. References: the radius's standard deviation over the phases is A(z) / sqrt(2) times the
// window's response to the wave, exp(sigma^2 (k^2 - kappa^2) / 2) (a Gaussian of width sigma acting on
// exp((k + i kappa) z)); the fit of ln A(z) gives k, and delta0 / sqrt(2) times that response, within
// 3 % (the particles crossing the wavy surface scatter the windowed radius by about 0.2 % of R; each
// station's standard deviation is within 1 % of its reference here, measured); axis_deviation_rms
// = the r.m.s. of the offsets within 2 % (the same scatter moves the centroids by about 0.07 d0).
// The speeds: a straight column whose liquid moves at the Poiseuille profile of a mean speed U(z)
// that grows linearly along the jet, v_z = -2 U(z) (1 - r^2 / R^2): per station the volume-weighted
// mean speed is U(z_k) and the momentum speed (sum v_z^2 / sum |v_z|) 4/3 U(z_k), both exact for the
// continuous profile (the window's spread adds sigma^2 U'^2 / U, 4e-4 of U here); the particles'
// random places scatter them by about 1 %, so within 2 %. The liquid above the exit is driven: its
// momentum speed is 4/3 int U^2 dz / int U dz over the 1 mm above the exit, and the change is the
// last station's 4/3 U over it, less 1, within 0.01.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "solver/kinds/jet/column_profile.hpp"
#include "tests/unit/lattice.hpp"

using namespace jetsph;

namespace {
constexpr int kPhases = 32;
constexpr double kD0 = 0.1e-3, kR = 1.0e-3, kDelta0 = 5e-5, kRate = 500.0;  // A(z) = delta0 exp(k z), z in m
constexpr double kWave = 2 * std::numbers::pi / 4e-3;                       // kappa, a 4 mm wave
constexpr double kDepth = 3e-3, kAbove = 1e-3;                               // the column: 1 mm above the exit to 3 mm below

double offset_of(int o) { return 1e-4 * std::sin(1.0 + o); }

// Observation o: the particles of cells (x, y, z) d0 placed at random in their cell, kept where
// their distance from the (offset) axis is below r(z) of phase o.
// U(z) of the speed test: 0.5 m/s at the exit, 10 % more per millimetre
double mean_speed(double z) { return 0.5 * (1 + z / 10e-3); }

State observation(int o, Clusters& sets, bool wave = true) {
  State s = test::empty_state(kD0);
  std::mt19937 gen(7 + o);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double phi = 2 * std::numbers::pi * o / kPhases, a = offset_of(o);
  const long n = std::lround(1.2 * kR / kD0);
  for (long k = -std::lround(kAbove / kD0); k < std::lround(kDepth / kD0); ++k)
    for (long j = -n; j < n; ++j)
      for (long i = -n; i < n; ++i) {
        const Vec3 x = kD0 * Vec3(i + u(gen), j + u(gen), -(k + u(gen)));
        const double z = -x.z(), A = wave ? kDelta0 * std::exp(kRate * z) : 0.0, r = std::hypot(x.x(), x.y());
        if (r >= kR + A * std::cos(kWave * z - phi)) continue;
        s.fluid.add(x + Vec3(a, 0, 0), Vec3(0, 0, -2 * mean_speed(z) * (1 - r * r / (kR * kR))), s.next_id++);
        s.fluid.driven.back() = !wave && z < 0;  // the speed test's liquid above the exit
      }
  sets.label.assign(s.fluid.size(), 0);
  return s;
}
}  // namespace

TEST(ColumnProfile, AxisDeviationAndSpatialGrowthOfAVaricoseWave) {
  ColumnProfile profile;
  double offset2 = 0;
  for (int o = 0; o < kPhases; ++o) {
    Clusters sets;
    const State s = observation(o, sets);
    profile.observe(s, sets, 0);
    offset2 += offset_of(o) * offset_of(o);
  }
  nlohmann::json m;
  profile.metrics(kD0, kR, 0.0, m);
  const double sigma = ColumnProfile::kSlice * kD0;
  const double response = std::exp(0.5 * sigma * sigma * (kRate * kRate - kWave * kWave));
  const double delta0 = kDelta0 / std::sqrt(2.0) * response;
  EXPECT_NEAR(m["axis_deviation_rms"].get<double>(), std::sqrt(offset2 / kPhases), 0.02 * std::sqrt(offset2 / kPhases));
  EXPECT_NEAR(m["column_growth_rate_spatial"].get<double>(), kRate, 0.03 * kRate);
  EXPECT_NEAR(m["disturbance_at_exit"].get<double>(), delta0, 0.03 * delta0);
  EXPECT_NEAR(m["disturbance_at_exit_relative"].get<double>(), delta0 / kR, 0.03 * delta0 / kR);
  // the stations whose window the column fills: (k + 1/2) 2 d0 + 4 sigma <= 3 mm
  EXPECT_EQ(m["column_profile"]["z"].size(), 11u);
  EXPECT_EQ(m["column_profile_observations"].get<int>(), kPhases);
}

TEST(ColumnProfile, SpeedsOfAPoiseuilleColumn) {
  ColumnProfile profile;
  for (int o = 0; o < kPhases; ++o) {
    Clusters sets;
    profile.observe(observation(o, sets, false), sets, 0);
  }
  nlohmann::json m;
  profile.metrics(kD0, kR, 0.0, m);
  const auto& p = m["column_profile"];
  ASSERT_EQ(p["z"].size(), 11u);
  for (std::size_t k = 0; k < p["z"].size(); ++k) {
    const double U = mean_speed(p["z"][k].get<double>());
    EXPECT_NEAR(p["speed_mean"][k].get<double>(), U, 0.02 * U) << k;
    EXPECT_NEAR(p["momentum_speed"][k].get<double>(), 4.0 / 3.0 * U, 0.02 * 4.0 / 3.0 * U) << k;
  }
  // U = 0.5 (1 + z / c) over z in [-a, 0]: int U dz = 0.5 (a - a^2 / 2c), int U^2 dz = 0.25 (a - a^2 / c + a^3 / 3c^2)
  const double a = kAbove, c = 10e-3;
  const double inflow = 4.0 / 3.0 * 0.25 * (a - a * a / c + a * a * a / (3 * c * c)) / (0.5 * (a - a * a / (2 * c)));
  EXPECT_NEAR(m["inflow_momentum_speed"].get<double>(), inflow, 0.02 * inflow);
  const double change = 4.0 / 3.0 * mean_speed(p["z"].back().get<double>()) / inflow - 1;
  EXPECT_NEAR(m["column_momentum_speed_change_relative"].get<double>(), change, 0.01);
}

TEST(ColumnProfile, SurvivesACheckpoint) {
  ColumnProfile a, b;
  for (int o = 0; o < 5; ++o) {
    Clusters sets;
    a.observe(observation(o, sets), sets, 0);
  }
  Archive ar;
  a.save(ar, "profile/");
  b.load(ar, "profile/");
  nlohmann::json ma, mb;
  a.metrics(kD0, kR, 1.0, ma);
  b.metrics(kD0, kR, 1.0, mb);
  EXPECT_EQ(ma, mb);
}
