// M4 cubic spline: normalisation, zero first moment of the gradient, gradient against finite
// differences. Reference: integral W dV = 1 and integral grad W dV = 0 (Monaghan 1992).
#include <gtest/gtest.h>

#include "solver/core/kernel.hpp"

using jetsph::CubicSpline;
using jetsph::Vec3;

namespace {
// Midpoint sum over a lattice of spacing dx, offset so no point falls on r = 0 symmetrically.
template <class F>
void lattice_integral(const CubicSpline& k, double dx, const Vec3& offset, F&& f) {
  const int reach = static_cast<int>(k.support / dx) + 2;
  for (int i = -reach; i <= reach; ++i)
    for (int j = -reach; j <= reach; ++j)
      for (int l = -reach; l <= reach; ++l) f(dx * Vec3(i, j, l) + offset, dx * dx * dx);
}
}  // namespace

TEST(Kernel, NormalisedOnALattice) {
  for (double h : {0.5e-3, 1.3e-3}) {
    const CubicSpline k(h);
    double sum = 0;
    lattice_integral(k, h / 8, Vec3(0.3, 0.1, 0.7) * h / 8, [&](const Vec3& x, double dv) { sum += k.W(x.norm()) * dv; });
    EXPECT_NEAR(sum, 1.0, 1e-3) << "h = " << h;
  }
}

TEST(Kernel, GradientIntegratesToZero) {
  const double h = 1e-3;
  const CubicSpline k(h);
  Vec3 sum = Vec3::Zero();
  double scale = 0;
  lattice_integral(k, h / 8, Vec3(0.3, 0.1, 0.7) * h / 8, [&](const Vec3& x, double dv) {
    const Vec3 g = k.gradW(x, x.norm());
    sum += g * dv;
    scale += g.norm() * dv;
  });
  EXPECT_LT(sum.norm(), 1e-3 * scale);
}

TEST(Kernel, GradientMatchesFiniteDifferences) {
  const double h = 1e-3;
  const CubicSpline k(h);
  for (double q : {0.1, 0.5, 0.99, 1.01, 1.5, 1.9}) {
    const Vec3 x = q * h * Vec3(0.48, -0.6, 0.64);  // unit direction
    const Vec3 g = k.gradW(x, x.norm());
    for (int a = 0; a < 3; ++a) {
      const double eps = 1e-7 * h;
      Vec3 xp = x, xm = x;
      xp[a] += eps;
      xm[a] -= eps;
      const double fd = (k.W(xp.norm()) - k.W(xm.norm())) / (2 * eps);
      EXPECT_NEAR(g[a], fd, 1e-6 * k.sigma / h) << "q = " << q << " axis " << a;
    }
  }
  EXPECT_EQ(k.W(2.0 * h), 0.0);
  EXPECT_EQ(k.dWdr(2.0 * h), 0.0);
  EXPECT_GT(k.W(1.999 * h), 0.0);
}
