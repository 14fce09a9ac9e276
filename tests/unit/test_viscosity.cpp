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

// A free block (surface particles too) with random velocities: the total force, relative to the
// sum of its magnitudes, is round-off.
void expect_momentum_conserved(Viscosity::Form form, unsigned seed) {
  Prepared p = prepare(test::lattice(10, false, 0.2));
  std::mt19937 gen(seed);
  std::normal_distribution<double> n(0, 0.1);
  for (auto& v : p.s.fluid.v) v = Vec3(n(gen), n(gen), n(gen));
  Viscosity visc(p.s, form);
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

TEST(Viscosity, ConservesLinearMomentum) { expect_momentum_conserved(Viscosity::Form::diffusion, 3); }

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

// The "stress" form: momentum diffusion plus the divergence of mu (grad v)^T
// (transposed_viscous_stress.hpp), pairwise antisymmetric like the diffusion.
TEST(ViscousStress, ConservesLinearMomentum) { expect_momentum_conserved(Viscosity::Form::stress, 5); }

TEST(ViscousStress, ACompressionFeelsTheWholeStress) {
  // u_x = sin(2 pi x / L) in a periodic box: div(mu (grad v + grad v^T)) = 2 mu u'' = -2 mu k^2 u,
  // twice the momentum diffusion's mu lap u (textbook: mu lap v + mu grad div v), within 10 % of its
  // amplitude at 12 particles a wavelength, as for the diffusion alone (measured 9 % low).
  Prepared p = prepare(test::lattice(12, true));
  const double L = 12 * p.s.d0, k = 2 * M_PI / L, nu = p.s.mu / p.s.rho0;
  for (std::size_t i = 0; i < p.s.fluid.size(); ++i) p.s.fluid.v[i] = Vec3(std::sin(k * p.s.fluid.x[i].x()), 0, 0);
  Viscosity visc(p.s, Viscosity::Form::stress);
  visc.accelerate(p.s, p.nb);
  for (std::size_t i = 0; i < p.s.fluid.size(); i += 37) {
    const double exact = -2 * nu * k * k * std::sin(k * p.s.fluid.x[i].x());
    EXPECT_NEAR(p.s.fluid.a[i].x(), exact, 0.2 * nu * k * k) << "particle " << i;
  }
}

TEST(ViscousStress, AFreeSurfaceFeelsTheShearStressOfTheLiquidBelow) {
  // A slab of 24^3 particles, periodic in x and y, free at z = 0 and z = 24 d0, with w = W sin(k x)
  // (k = 2 pi / 24 d0): the shear stress sigma_xz = mu dw/dx = mu k W cos(k x) ends at the free
  // surface, so the liquid above the mid-plane feels the traction -sigma_xz per area in x (textbook:
  // the divergence of a stress that jumps to zero), u being zero. Momentum diffusion carries none of
  // it (its cut sum carries mu du/dz = 0 here); the stress form carries all of it, within 5 % of the
  // amplitude (measured 2.7 % low: the kernel's smoothing of the sine at 24 particles a wavelength).
  constexpr int n = 24;
  State s0 = test::lattice(n, true);
  s0.box.periodic = {true, true, false};
  Prepared p = prepare(std::move(s0));
  const double d0 = p.s.d0, k = 2 * M_PI / (n * d0), W = 0.01, mid = 0.5 * n * d0;
  for (std::size_t i = 0; i < p.s.fluid.size(); ++i) p.s.fluid.v[i] = Vec3(0, 0, W * std::sin(k * p.s.fluid.x[i].x()));
  const double scale = p.s.mu * k * W * n * d0 * d0;  // the traction's amplitude on a column of x
  for (const auto form : {Viscosity::Form::diffusion, Viscosity::Form::stress}) {
    for (auto& a : p.s.fluid.a) a = Vec3::Zero();
    Viscosity visc(p.s, form);
    visc.accelerate(p.s, p.nb);
    std::vector<double> Fx(n, 0.0);  // the upper half's force in x, per column of x
    for (std::size_t i = 0; i < p.s.fluid.size(); ++i)
      if (p.s.fluid.x[i].z() > mid) Fx[static_cast<int>(p.s.fluid.x[i].x() / d0)] += p.s.m * p.s.fluid.a[i].x();
    for (int c = 0; c < n; ++c) {
      const double traction = -scale * std::cos(k * (c + 0.5) * d0);
      const double expected = form == Viscosity::Form::stress ? traction : 0.0;
      EXPECT_NEAR(Fx[c], expected, 0.05 * scale) << "column " << c << (form == Viscosity::Form::stress ? ", stress" : ", diffusion");
    }
  }
}

TEST(ViscousStress, UniformVelocityGivesNoForce) {
  Prepared p = prepare(test::lattice(9, false, 0.2));  // free block: the surface's cut sums too
  for (auto& v : p.s.fluid.v) v = Vec3(0.3, -0.2, 0.1);
  Viscosity visc(p.s, Viscosity::Form::stress);
  visc.accelerate(p.s, p.nb);
  for (const auto& a : p.s.fluid.a) EXPECT_LT(a.norm(), 1e-12);
}
