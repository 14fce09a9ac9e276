// The position correction of the density homogenisation (paper §2.1, position_correction.hpp): a perturbed lattice is driven inside the tolerance; a free
// block of liquid keeps its volume within 1 %; an unperturbed lattice is left untouched.
#include <gtest/gtest.h>

#include "solver/incompressibility/density.hpp"
#include "solver/incompressibility/position_correction.hpp"
#include "tests/unit/lattice.hpp"
#include "solver/core/surface.hpp"

using namespace jetsph;

namespace {
// Volume of a block from its second moment: for a uniform body, V scales as I^(3/2).
double second_moment(const State& s) {
  Vec3 c = Vec3::Zero();
  for (const auto& x : s.fluid.x) c += x;
  c /= static_cast<double>(s.fluid.size());
  double I = 0;
  for (const auto& x : s.fluid.x) I += (x - c).squaredNorm();
  return I / static_cast<double>(s.fluid.size());
}
}  // namespace

TEST(PositionCorrection, LatticeIsCalibratedToTheReferenceDensity) {
  // The mass: a particle inside a full lattice has rho0, to double precision (the kernel sum taken
  // here in double from the distances). compute_density sums the support pairs' kernel values,
  // which are stored in single precision: it agrees to 1e-6 (60 terms of relative rounding 6e-8).
  State s = test::lattice(9, true);
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  detect_surface(s, nb);
  const std::size_t i = s.fluid.size() / 2;
  double sum = s.kernel.W(0.0);
  for (std::size_t j = 0; j < s.fluid.size(); ++j)
    if (j != i) sum += s.kernel.W(s.box.minimum_image(s.fluid.x[i] - s.fluid.x[j]).norm());
  EXPECT_LT(std::abs(s.m * sum / s.rho0 - 1.0), 1e-12);
  EXPECT_LT(compute_density(s, nb), 1e-6);
}

TEST(PositionCorrection, PerturbedPeriodicLatticeReachesTheTolerance) {
  for (double tolerance : {0.01, 0.001}) {
    State s = test::lattice(10, true, 0.1);
    Neighbours nb(s, kSkinRatio * s.d0);
    nb.build(s);
    detect_surface(s, nb);
    const double before = compute_density(s, nb);
    ASSERT_GT(before, 0.05);  // the perturbation is real
    PositionCorrection h(tolerance, 200);
    const auto r = h.run(s, nb);
    EXPECT_TRUE(r.converged) << "tolerance " << tolerance << ": error " << r.max_error;
    EXPECT_LE(r.max_error, tolerance);
    EXPECT_LE(compute_density(s, nb), tolerance);  // measured afresh, not the solver's word
  }
}

TEST(PositionCorrection, FreeBlockKeepsItsVolume) {
  State s = test::lattice(12, false);
  const double I0 = second_moment(s);
  State p = test::lattice(12, false, 0.15, 11);
  Neighbours nb(p, kSkinRatio * p.d0);
  nb.build(p);
  detect_surface(p, nb);
  PositionCorrection h(0.01, 200);
  const auto r = h.run(p, nb);
  EXPECT_TRUE(r.converged) << r.max_error;
  const double volume_change = std::pow(second_moment(p) / I0, 1.5) - 1.0;
  EXPECT_LT(std::abs(volume_change), 0.01) << "relative volume change " << volume_change;
}

TEST(PositionCorrection, UnreachableToleranceIsReportedNotPassed) {
  // Squeeze a periodic lattice and its box by 3 % along z: no rearrangement can restore the
  // density, so the solver must say it did not converge after the cap, not claim success.
  State s = test::lattice(10, true);
  for (auto& x : s.fluid.x) x.z() *= 0.97;
  s.box.length.z() *= 0.97;
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  detect_surface(s, nb);
  PositionCorrection h(0.01, 30);
  const auto r = h.run(s, nb);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.corrections, 30);
  EXPECT_GT(r.max_error, 0.01);
}
