// Morris viscosity (paper eq. 1): pairwise antisymmetric, so total momentum is conserved to
// round-off; zero for a uniform velocity field; diffuses a shear (sign check).
#include <gtest/gtest.h>

#include <random>

#include "solver/effects/viscosity.hpp"
#include "solver/incompressibility/density.hpp"
#include "tests/unit/lattice.hpp"
#include "solver/core/surface.hpp"

using namespace jetsph;

namespace {
struct Prepared {
  State s;
  Neighbours nb;
};
Prepared prepare(State s) {
  s.mu = 1e-3;
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  detect_surface(s, nb);
  compute_density(s, nb);
  return {std::move(s), std::move(nb)};
}
}  // namespace

TEST(Viscosity, ConservesLinearMomentum) {
  Prepared p = prepare(test::lattice(10, false, 0.2));  // free block: surface particles too
  std::mt19937 gen(3);
  std::normal_distribution<double> n(0, 0.1);
  for (auto& v : p.s.fluid.v) v = Vec3(n(gen), n(gen), n(gen));
  Viscosity visc(p.s);
  visc.accelerate(p.s, p.nb);
  Vec3 total = Vec3::Zero();
  double scale = 0;
  for (std::size_t i = 0; i < p.s.fluid.size(); ++i) {
    total += p.s.m * p.s.fluid.a[i];
    scale += p.s.m * p.s.fluid.a[i].norm();
  }
  ASSERT_GT(scale, 0);
  EXPECT_LT(total.norm(), 1e-12 * scale);
}

TEST(Viscosity, UniformVelocityGivesNoForce) {
  Prepared p = prepare(test::lattice(9, true, 0.2));
  for (auto& v : p.s.fluid.v) v = Vec3(0.3, -0.2, 0.1);
  Viscosity visc(p.s);
  visc.accelerate(p.s, p.nb);
  for (const auto& a : p.s.fluid.a) EXPECT_EQ(a.norm(), 0.0);
}

TEST(Viscosity, SmoothsAShear) {
  // u_x = sin(2 pi z / L) in a periodic box: the analytic Laplacian is -(2 pi/L)^2 u,
  // a = nu lap u. Morris's form is second-order accurate; 10 % at 12 particles a wavelength.
  Prepared p = prepare(test::lattice(12, true));
  const double L = 12 * p.s.d0, k = 2 * M_PI / L, nu = p.s.mu / p.s.rho0;
  for (std::size_t i = 0; i < p.s.fluid.size(); ++i) p.s.fluid.v[i] = Vec3(std::sin(k * p.s.fluid.x[i].z()), 0, 0);
  Viscosity visc(p.s);
  visc.accelerate(p.s, p.nb);
  for (std::size_t i = 0; i < p.s.fluid.size(); i += 37) {
    const double exact = -nu * k * k * std::sin(k * p.s.fluid.x[i].z());
    EXPECT_NEAR(p.s.fluid.a[i].x(), exact, 0.1 * nu * k * k) << "particle " << i;
  }
}
