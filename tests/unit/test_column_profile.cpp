// The jet column's profile (solver/kinds/jet/column_profile.hpp) on constructed observations whose
// answer is known: slices whose centroids sit at known offsets from the axis, and whose particle
// counts alternate between two volume-equivalent radii r1 = R and r2 = R + 2 A(z) over six
// observations, so that the standard deviation of the radius in each slice is A(z) = delta0 exp(k z).
// References: axis_deviation_rms = sqrt(mean of the squared offsets) exactly; the fit of ln A(z)
// gives k and delta0 within 1 % (the counts are whole particles: about 5,700 per slice, so r is
// rounded by at most 4e-5 of itself, 0.13 % of the smallest A).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "solver/kinds/jet/column_profile.hpp"
#include "tests/unit/lattice.hpp"

using namespace jetsph;

namespace {
constexpr int kSlices = 8;
constexpr double kD0 = 0.05e-3, kR = 1.5e-3, kDelta0 = 5e-5, kRate = 2000.0;  // A(z) = delta0 exp(k z), z in m

// One observation: slice k holds the particles of radius r_k, all at its centre, offset by (a_k, 0).
State observation(bool wide, Clusters& sets, double& offset2_sum) {
  State s = test::empty_state(kD0);
  const double dz = ColumnProfile::kSlice * s.d0, V = s.m / s.rho0;
  offset2_sum = 0;
  for (int k = 0; k < kSlices; ++k) {
    const double z = (k + 0.5) * dz, A = kDelta0 * std::exp(kRate * z);
    const double r = wide ? kR + 2 * A : kR;
    const long n = std::lround(std::numbers::pi * dz * r * r / V);
    const double offset = 1e-5 * (k % 3);
    for (long p = 0; p < n; ++p) s.fluid.add(Vec3(offset, 0, -z), Vec3::Zero(), s.next_id++);
    offset2_sum += offset * offset;
  }
  sets.label.assign(s.fluid.size(), 0);
  return s;
}
}  // namespace

TEST(ColumnProfile, AxisDeviationAndSpatialGrowthOfConstructedSlices) {
  ColumnProfile profile;
  double offset2 = 0;
  for (int o = 0; o < 6; ++o) {
    Clusters sets;
    const State s = observation(o % 2 == 1, sets, offset2);
    profile.observe(s, sets, 0);
  }
  nlohmann::json m;
  profile.metrics(kD0, kR, 0.0, m);
  EXPECT_NEAR(m["axis_deviation_rms"].get<double>(), std::sqrt(offset2 / kSlices), 1e-15);
  EXPECT_NEAR(m["column_growth_rate_spatial"].get<double>(), kRate, 0.01 * kRate);
  EXPECT_NEAR(m["disturbance_at_exit"].get<double>(), kDelta0, 0.01 * kDelta0);
  EXPECT_NEAR(m["disturbance_at_exit_relative"].get<double>(), kDelta0 / kR, 0.01 * kDelta0 / kR);
  EXPECT_EQ(m["column_profile"]["z"].size(), static_cast<std::size_t>(kSlices));
  EXPECT_EQ(m["column_profile_observations"].get<int>(), 6);
}

TEST(ColumnProfile, SurvivesACheckpoint) {
  ColumnProfile a, b;
  double offset2 = 0;
  for (int o = 0; o < 5; ++o) {
    Clusters sets;
    a.observe(observation(o % 2 == 0, sets, offset2), sets, 0);
  }
  Archive ar;
  a.save(ar, "profile/");
  b.load(ar, "profile/");
  nlohmann::json ma, mb;
  a.metrics(kD0, kR, 1.0, ma);
  b.metrics(kD0, kR, 1.0, mb);
  EXPECT_EQ(ma, mb);
}
