// The relaxed arrangement (arrangement.hpp) of a lattice sphere, R = 6 d0 (905 particles): every
// particle ends inside the body, at least half a spacing in; the lattice's layers are gone: the
// order parameter |sum_i exp(2 pi i x_i / d0)| / N along each axis is 1 on the lattice and about
// N^(-1/2) = 0.033 for a random set; below 0.1 required (measured 0.030, 0.018, 0.055; from a
// lattice jittered by 0.3 d0 instead of 0.8 the relaxation falls back towards it: 0.21-0.28, fails);
// the kernel sums (with the part beyond the body) within +-1 % of their mean, the homogenising
// tolerance of both pressure methods (measured spread 1.7 %, i.e. +-0.9 %); no pairs: every
// particle's nearest neighbour at least 0.7 d0 away (the M4 kernel at h = 1.3 d0, some 75
// neighbours, pairs under a background pressure, Dehnen & Aly 2012: without the packing's
// anti-clumping term a relaxed R = 7 d0 drop had its nearest neighbours 0.47 d0 away on average,
// the closest 0.006 d0, and here 0.0003 d0; measured with it 0.90 d0); the same arrangement for 1 and 2 threads,
// another for another seed.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "solver/core/arrangement.hpp"
#include "tests/unit/lattice.hpp"

using namespace jetsph;

namespace {
constexpr double kRadius = 6.0;  // in d0

State lattice_sphere() {
  State s = test::empty_state();
  const int n = static_cast<int>(kRadius) + 1;
  for (int k = -n; k < n; ++k)
    for (int j = -n; j < n; ++j)
      for (int i = -n; i < n; ++i) {
        const Vec3 x = s.d0 * Vec3(i + 0.5, j + 0.5, k + 0.5);
        if (x.norm() < kRadius * s.d0) s.fluid.add(x, Vec3::Zero(), s.next_id++);
      }
  return s;
}

std::function<double(const Vec3&)> sphere(double R) {
  return [R](const Vec3& x) { return x.norm() - R; };
}

double layer_order(const State& s, int axis) {
  std::complex<double> sum = 0;
  for (const auto& x : s.fluid.x) sum += std::polar(1.0, 2 * std::numbers::pi * x[axis] / s.d0);
  return std::abs(sum) / static_cast<double>(s.fluid.size());
}
}  // namespace

TEST(Arrangement, ARelaxedSphereHasNoLatticeLayersAndAnEvenDensity) {
  State s = lattice_sphere();
  ASSERT_NEAR(layer_order(s, 2), 1.0, 1e-12);
  const double R = kRadius * s.d0;
  const ArrangementRelaxation r = relax_arrangement(s, sphere(R), 0.8, 1);
  for (const auto& x : s.fluid.x) EXPECT_LE(x.norm(), R - 0.5 * s.d0 + 1e-9 * s.d0);
  for (int axis = 0; axis < 3; ++axis) EXPECT_LT(layer_order(s, axis), 0.1) << "axis " << axis;
  EXPECT_LT(0.5 * r.density_spread, 0.01 * r.density_mean) << "mean " << r.density_mean << ", spread " << r.density_spread;
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < s.fluid.size(); ++i)
    for (std::size_t j = i + 1; j < s.fluid.size(); ++j) nearest = std::min(nearest, (s.fluid.x[i] - s.fluid.x[j]).norm());
  EXPECT_GE(nearest, 0.7 * s.d0) << "the relaxation paired particles";
  EXPECT_GT(r.iterations, 0);
}

TEST(Arrangement, IsTheSameForAnyThreadCountAndAnotherForAnotherSeed) {
  const int threads = omp_get_max_threads();
  State a = lattice_sphere(), b = lattice_sphere(), c = lattice_sphere();
  const double R = kRadius * a.d0;
  omp_set_num_threads(1);
  relax_arrangement(a, sphere(R), 0.8, 1);
  omp_set_num_threads(2);
  relax_arrangement(b, sphere(R), 0.8, 1);
  relax_arrangement(c, sphere(R), 0.8, 2);
  omp_set_num_threads(threads);
  EXPECT_EQ(a.fluid.x, b.fluid.x);
  EXPECT_NE(a.fluid.x, c.fluid.x);
}
