// The rate projection of the position method (rate_projection.hpp, DFSPH's divergence solve, Bender &
// Koschier 2015): it removes the compressive part of a velocity field and leaves a divergence-free
// one alone. References: the solver's stopping rule dt max|D_i| <= tolerance / 10, with D_i the
// kernel-corrected rate row; a rigid rotation (div v = 0, every row exactly zero) is kept; the
// least-squares linear fit of the interior velocity has its divergence within the stopping rule.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "solver/core/kernel_correction.hpp"
#include "solver/core/surface.hpp"
#include "solver/incompressibility/rate_projection.hpp"
#include "tests/unit/lattice.hpp"

using namespace jetsph;

namespace {

Vec3 centroid(const State& s) {
  Vec3 c = Vec3::Zero();
  for (const auto& x : s.fluid.x) c += x;
  return c / static_cast<double>(s.fluid.size());
}

// The largest kernel-corrected rate |D_i| = |sum_j V (v_i - v_j) . L_i grad_i W_ij|.
double max_rate(const State& s, const Neighbours& nb) {
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0;
  double worst = 0;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    const Eigen::Matrix3d L = kernel_correction(s, P, i);
    double D = 0;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k)
      D += ((V * P.g(k)) * (L * P.x(k))).dot(s.fluid.v[i] - s.fluid.v[P.j(k)]);
    worst = std::max(worst, std::abs(D));
  }
  return worst;
}

// B of the least-squares fit v = a + B (x - c) over the interior particles (neither surface nor
// near-surface).
Eigen::Matrix3d interior_velocity_gradient(const State& s, const Vec3& c) {
  std::vector<std::size_t> in;
  for (std::size_t i = 0; i < s.fluid.size(); ++i)
    if (!s.fluid.surface[i] && !s.fluid.near_surface[i]) in.push_back(i);
  Eigen::MatrixXd X(in.size(), 4), Y(in.size(), 3);
  for (std::size_t r = 0; r < in.size(); ++r) {
    X.row(r) << 1.0, (s.fluid.x[in[r]] - c).transpose();
    Y.row(r) = s.fluid.v[in[r]].transpose();
  }
  const Eigen::MatrixXd coef = X.colPivHouseholderQr().solve(Y);  // 4 x 3: rows a, then B^T
  return coef.bottomRows(3).transpose();
}

}  // namespace

TEST(RateProjection, RemovesACompressionAndKeepsARotation) {
  State s = test::lattice(16, false);  // a free block: surface rows included
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  detect_surface(s, nb);
  const Vec3 c = centroid(s);
  const Vec3 omega(0.0, 0.0, 10.0);  // rad/s
  const double expansion = 5.0;      // 1/s: div v = 15 1/s
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    const Vec3 r = s.fluid.x[i] - c;
    s.fluid.v[i] = omega.cross(r) + expansion * r;
  }
  const double tolerance = 0.01, dt = 1e-3;
  ASSERT_GT(dt * max_rate(s, nb), tolerance);  // there is something to remove
  RateProjection h(tolerance);
  EXPECT_GT(h.run(s, nb, dt), 0);
  EXPECT_LE(dt * max_rate(s, nb), 0.1 * tolerance * (1 + 1e-6));  // the stopping rule, measured afresh
  // Inside, the expansion falls by an order of magnitude at least (the rows by 15 x: 15 1/s to
  // the rule's 1 1/s). The outer layer keeps about a quarter of its outward speed
  // (docs/known-weaknesses.md): its one-sided rows do not see it; not asserted here.
  const Eigen::Matrix3d B = interior_velocity_gradient(s, c);
  EXPECT_LT(std::abs(B.trace()), 0.1 * 3 * expansion) << "divergence left inside: " << B.trace() << " 1/s";
  const Eigen::Matrix3d spin = 0.5 * (B - B.transpose());
  EXPECT_NEAR(spin(1, 0), omega.z(), 0.02 * omega.z()) << "the rotation is kept";
}

TEST(RateProjection, LeavesADivergenceFreeFieldUnchanged) {
  State s = test::lattice(10, false);
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  detect_surface(s, nb);
  const Vec3 c = centroid(s), omega(1.0, -2.0, 3.0);
  for (std::size_t i = 0; i < s.fluid.size(); ++i) s.fluid.v[i] = Vec3(0.1, 0, 0) + omega.cross(s.fluid.x[i] - c);
  const auto before = s.fluid.v;
  RateProjection h(0.01);
  EXPECT_EQ(h.run(s, nb, 1e-3), 0) << "every corrected row of a rigid motion is zero";
  for (std::size_t i = 0; i < s.fluid.size(); ++i) EXPECT_EQ(s.fluid.v[i], before[i]);
}
