// Kernel-gradient correction (Bonet & Lok 1999, solver/core/kernel_correction.hpp): with L_i the
// gradient estimate sum_j V (f_j - f_i) L_i grad_i W_ij is exact for every linear field f, inside
// a body and where its support is cut by the free surface, where the plain sum reads about half of
// a tangential gradient. Reference: the field's own gradient b. Tolerance 1e-5 relative: the
// support pairs hold x_ij and (dW/dr)/r in single precision (relative rounding 6e-8 per value).
#include <gtest/gtest.h>

#include "solver/core/kernel_correction.hpp"
#include "solver/core/surface.hpp"
#include "tests/unit/lattice.hpp"

using namespace jetsph;

namespace {

struct Estimates {
  double corrected_max = 0, plain_max = 0;  // largest |estimate - b| / |b| over the particles
  std::size_t uncorrected = 0;              // where the moment is nearly singular: L = I by design
};

Estimates linear_field_gradients(const State& s, const Neighbours& nb, const Vec3& b) {
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0;
  Estimates e;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    Vec3 sum = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const double df = b.dot(s.fluid.x[P.j(k)] - s.fluid.x[i]);  // f = a + b.x, from the positions
      sum += (V * df * P.g(k)) * P.x(k);
    }
    e.plain_max = std::max(e.plain_max, (sum - b).norm() / b.norm());
    const Eigen::Matrix3d L = kernel_correction(s, P, i);
    if (L == Eigen::Matrix3d::Identity()) {
      ++e.uncorrected;
      continue;
    }
    e.corrected_max = std::max(e.corrected_max, (L * sum - b).norm() / b.norm());
  }
  return e;
}

}  // namespace

TEST(KernelCorrection, GradientOfALinearFieldIsExactInsideAndAtTheSurface) {
  State s = test::lattice(8, false, 0.1, 3);  // a free block, jittered by 0.1 d0
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  const Vec3 b(3.0, -1.0, 2.0);
  const Estimates e = linear_field_gradients(s, nb, b);
  EXPECT_LT(e.corrected_max, 1e-5);
  // det M < kMinCorrectionDeterminant only at the block's corners and edges, where the support
  // is cut by two or three faces: a few per cent of the particles at most.
  EXPECT_LT(e.uncorrected, s.fluid.size() / 10) << e.uncorrected << " of " << s.fluid.size() << " uncorrected";
  EXPECT_GT(e.plain_max, 0.2) << "the plain sum is wrong where the support is cut (the test can fail)";
}

TEST(KernelCorrection, IsTheIdentityWhereTheMomentIsSingular) {
  // Two particles: the moment has rank one, so no correction is applied (L = I).
  State s = test::empty_state();
  s.fluid.add(Vec3::Zero(), Vec3::Zero(), s.next_id++);
  s.fluid.add(Vec3(s.d0, 0, 0), Vec3::Zero(), s.next_id++);
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  EXPECT_TRUE(kernel_correction(s, nb.support(), 0).isApprox(Eigen::Matrix3d::Identity()));
}

// Neighbours::corrections keeps one L_i per particle for the current support pairs: it must be the
// kernel_correction of those pairs, also after the particles moved and the pairs were refreshed,
// and after the particle mass changed (L scales with 1 / V). Reference: kernel_correction itself,
// exactly (the same sums).
TEST(KernelCorrection, TheNeighboursKeepTheCorrectionsOfTheirCurrentPairs) {
  State s = test::lattice(6, false, 0.1, 7);
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  auto expect_current = [&](const char* when) {
    const std::vector<Eigen::Matrix3d>& L = nb.corrections(s);
    ASSERT_EQ(L.size(), s.fluid.size()) << when;
    for (std::size_t i = 0; i < s.fluid.size(); ++i)
      ASSERT_TRUE(L[i] == kernel_correction(s, nb.support(), i)) << when << ", particle " << i;
  };
  expect_current("after the build");
  for (std::size_t i = 0; i < s.fluid.size(); ++i) s.fluid.x[i] *= 1.0 + 0.02 * static_cast<double>(i % 3);
  nb.refresh(s);
  expect_current("after a move");
  s.m *= 1.1;
  expect_current("after the mass changed");
}
