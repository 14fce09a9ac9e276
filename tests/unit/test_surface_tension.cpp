// Laplace pressure of the two-plane curvature estimate (paper eqs. 2-3) on lattice-sampled
// analytic shapes. References: sphere P_L = 2 gamma / R, cylinder P_L = gamma / R; at R >= 7.5 d0
// the mean over surface particles must be within 10 % (issue 3). Hard cases must stay finite.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "solver/effects/surface_tension.hpp"
#include "solver/effects/surface_velocity_filter.hpp"
#include "solver/incompressibility/density.hpp"
#include "solver/kinds/column.hpp"
#include "tests/unit/lattice.hpp"
#include "solver/core/surface.hpp"

using namespace jetsph;

namespace {
struct Estimate {
  double mean = 0, scatter = 0;
  int surface = 0;
};

// P_L of every particle (0 off the surface), as the solver's first step computes it.
std::vector<double> laplace_pressure_field(State s, double gamma, int plane_pairs) {
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  detect_surface(s, nb);
  compute_density(s, nb);
  SurfaceTension st(gamma, 0.5, plane_pairs, VelocityFilter{});
  st.prepare(s, nb);
  return st.laplace_pressure();
}

Estimate laplace_pressure(const State& s, double gamma, int plane_pairs = 2) {
  double sum = 0, sum2 = 0;
  Estimate e;
  for (double p : laplace_pressure_field(s, gamma, plane_pairs)) {
    EXPECT_TRUE(std::isfinite(p));
    if (p == 0.0) continue;
    sum += p;
    sum2 += p * p;
    ++e.surface;
  }
  if (e.surface) {
    e.mean = sum / e.surface;
    e.scatter = std::sqrt(std::max(0.0, sum2 / e.surface - e.mean * e.mean));
  }
  return e;
}

State sphere(double R) {  // R in particle diameters
  State s = test::empty_state();
  const int n = static_cast<int>(R) + 2;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        const Vec3 x(i + 0.5, j + 0.5, k + 0.5);
        if (x.norm() < R) s.fluid.add(s.d0 * x, Vec3::Zero(), s.next_id++);
      }
  return s;
}

State cylinder(double R, int length = 12) {  // periodic along z
  State s = test::empty_state();
  s.box.periodic = {false, false, true};
  s.box.length = Vec3(0, 0, length * s.d0);
  const int n = static_cast<int>(R) + 2;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = 0; k < length; ++k) {
        const Vec3 x(i + 0.5, j + 0.5, k + 0.5);
        if (std::hypot(x.x(), x.y()) < R) s.fluid.add(s.d0 * x, Vec3::Zero(), s.next_id++);
      }
  return s;
}
}  // namespace

// Lattice-sampled spheres and cylinders against 2 gamma / R and gamma / R, with one plane pair
// (the paper's two orthogonal planes), two (the default) and three: 10 % at R >= 7.5 d0, 20 %
// below. Measured with two pairs: spheres -3.1, -2.6, -1.3, -1.8, -2.6 %; cylinders -0.9, +0.8,
// -0.3, -3.0, -5.6 %.
TEST(SurfaceTension, SphereLaplacePressure) {
  const double gamma = 0.0728;
  for (int pairs : {1, 2, 3})
    for (double R : {4.0, 6.0, 7.5, 10.0, 15.0}) {
      const State s = sphere(R);
      const Estimate e = laplace_pressure(s, gamma, pairs);
      const double reference = 2 * gamma / (R * s.d0);
      const double error = e.mean / reference - 1;
      std::printf("sphere R = %4.1f d0, %d plane pair(s): mean P_L error %+.1f %%, scatter %.1f %%\n", R, pairs,
                  100 * error, 100 * e.scatter / reference);
      if (R >= 7.5) EXPECT_LT(std::abs(error), 0.10) << "sphere R = " << R << " d0, pairs " << pairs;
      EXPECT_LT(std::abs(error), 0.20) << "sphere R = " << R << " d0, pairs " << pairs;
      EXPECT_LT(e.scatter / reference, 0.5) << "R = " << R << ", pairs " << pairs;
    }
}

TEST(SurfaceTension, CylinderLaplacePressure) {
  const double gamma = 0.0728;
  for (int pairs : {1, 2, 3})
    for (double R : {4.0, 6.0, 7.5, 10.0, 15.0}) {
      const State s = cylinder(R);
      const Estimate e = laplace_pressure(s, gamma, pairs);
      const double reference = gamma / (R * s.d0);
      const double error = e.mean / reference - 1;
      std::printf("cylinder R = %4.1f d0, %d plane pair(s): mean P_L error %+.1f %%, scatter %.1f %%\n", R, pairs,
                  100 * error, 100 * e.scatter / reference);
      if (R >= 7.5) EXPECT_LT(std::abs(error), 0.10) << "cylinder R = " << R << " d0, pairs " << pairs;
      EXPECT_LT(std::abs(error), 0.20) << "cylinder R = " << R << " d0, pairs " << pairs;
    }
}

// The response of P_L to the varicose mode r = R (1 + eps cos kz) of a lattice column, every
// particle moved by the eigenmode's displacement (divergence-free: the radial stretch comes with an
// axial compression). Reference: dP_L = gamma eps / R (x^2 - 1) cos kz, of which -1 is the
// azimuthal curvature 1/r, the part that drives the Rayleigh-Plateau instability. At R = 6 d0 and
// x = 0.4 (reference -0.84): one plane pair laid along the principal directions (shape operator)
// must read it within 15 %. Measured: one pair -0.89 (+6.4 %); two pairs (the default), whose
// 45-degree planes the axial compression biases, -0.55 (-35 %); both are printed.
TEST(SurfaceTension, PrincipalPlanesReadTheVaricoseResponse) {
  const double gamma = 0.0728, eps = 0.02, R_d0 = 6.0, x = 0.4;
  const int length = static_cast<int>(std::lround(2 * std::numbers::pi * R_d0 / x));
  const State rest = cylinder(R_d0, length);
  const double R = R_d0 * rest.d0, k = 2 * std::numbers::pi / (length * rest.d0), xk = k * R;
  State moved = rest;
  for (auto& p : moved.fluid.x) {
    p += Column::varicose_displacement(p, k, R, eps);
    moved.box.wrap(p);
  }
  for (int pairs : {1, 2}) {
    const std::vector<double> P[2] = {laplace_pressure_field(rest, gamma, pairs),
                                      laplace_pressure_field(moved, gamma, pairs)};
    // Least squares of dP = c0 + c1 cos kz over the particles that are surface in both states.
    double S[2][2] = {{0, 0}, {0, 0}}, b[2] = {0, 0};
    for (std::size_t i = 0; i < P[0].size(); ++i) {
      if (P[0][i] == 0.0 || P[1][i] == 0.0) continue;
      const double c = std::cos(k * moved.fluid.x[i].z()), dP = P[1][i] - P[0][i];
      S[0][0] += 1; S[0][1] += c; S[1][1] += c * c;
      b[0] += dP; b[1] += c * dP;
    }
    const double c1 = (S[0][0] * b[1] - S[0][1] * b[0]) / (S[0][0] * S[1][1] - S[0][1] * S[0][1]);
    const double reference = gamma * eps / R * (xk * xk - 1);
    std::printf("varicose response, x = %.3f, R = %.0f d0, %d plane pair(s): %.3f of gamma eps / R, reference %.3f "
                "(%+.1f %%)\n", xk, R_d0, pairs, c1 / (gamma * eps / R), xk * xk - 1, 100 * (c1 / reference - 1));
    if (pairs == 1) EXPECT_NEAR(c1, reference, 0.15 * std::abs(reference));
  }
}

TEST(SurfaceTension, FlatSurfaceHasNoCurvature) {
  // A periodic slab: its two free faces are flat, so P_L must vanish up to the lattice noise.
  State s = test::empty_state();
  s.box.periodic = {true, true, false};
  s.box.length = Vec3(10 * s.d0, 10 * s.d0, 0);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 6; ++k) s.fluid.add(s.d0 * Vec3(i + 0.5, j + 0.5, k + 0.5), Vec3::Zero(), s.next_id++);
  const double gamma = 0.0728;
  const Estimate e = laplace_pressure(s, gamma);
  EXPECT_GT(e.surface, 0) << "the faces are surface";
  EXPECT_LT(std::abs(e.mean), 0.01 * gamma / s.d0);
}

TEST(SurfaceTension, IsolatedParticleAndPairStayFinite) {
  for (int count : {1, 2, 3}) {
    State s = test::empty_state();
    for (int k = 0; k < count; ++k) s.fluid.add(s.d0 * Vec3(0.9 * k, 0.1 * k, 0), Vec3::Zero(), s.next_id++);
    const Estimate e = laplace_pressure(s, 0.0728);
    EXPECT_TRUE(std::isfinite(e.mean)) << count << " particles";
    EXPECT_LE(std::abs(e.mean), 0.0728 * 4.0 / s.d0 + 1e-12) << "clamped at |kappa| <= 2/d0 per plane";
  }
}

TEST(SurfaceVelocityFilter, SmoothFieldsPassAndParticleNoiseIsRemoved) {
  // A non-periodic 8^3 block: its faces, edges and corners are surface particles with one-sided
  // neighbourhoods. References: exactness of least-squares fits on the fields they span, to
  // round-off. (a) v = U + G x (uniform flow, rotation, strain) must pass both parts unchanged.
  // (b) A quadratic field v = U + G x + (x.Q x) e must pass the quadratic part (eps1 = 0) unchanged,
  // and the default blend (eps2 = 0.3, eps1 = 0.06) must change it by less than eps1 times its
  // quadratic part. (c) An alternating +-1 m/s particle-scale pattern on the surface particles must
  // lose at least half of eps1 + eps2 of its amplitude in one pass (the fits see almost none of it).
  State s = test::lattice(8, false);
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  detect_surface(s, nb);
  const Vec3 U(0.3, -0.2, 0.1);
  Eigen::Matrix3d G;
  G << 1, 2, 0, -2, 0.5, 1, 0, -1, -1.5;
  G *= 10.0;  // 1/s
  const VelocityFilter blend{0.3, 0.06}, quadratic_only{0.3, 0.0};
  std::vector<Vec3> dv;
  auto filter = [&](const VelocityFilter& eps) {  // v += the filter's change, as the effect applies it
    surface_velocity_change(s, nb, eps, dv);
    for (std::size_t i = 0; i < s.fluid.size(); ++i) s.fluid.v[i] += dv[i];
  };
  auto worst_change = [&](const std::vector<Vec3>& v) {
    double worst = 0;
    for (std::size_t i = 0; i < s.fluid.size(); ++i) worst = std::max(worst, (s.fluid.v[i] - v[i]).norm());
    return worst;
  };
  for (std::size_t i = 0; i < s.fluid.size(); ++i) s.fluid.v[i] = U + G * s.fluid.x[i];
  const auto v_linear = s.fluid.v;
  filter(blend);
  EXPECT_LT(worst_change(v_linear), 1e-12);

  Eigen::Matrix3d Q;
  Q << 2, 1, 0, 1, -1, 0.5, 0, 0.5, 3;
  Q *= 1e4;  // 1/(m s)
  const Vec3 c = s.fluid.x[s.fluid.size() / 2];
  double largest_quadratic = 0;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    const Vec3 d = s.fluid.x[i] - c;
    const double q = d.dot(Q * d);
    largest_quadratic = std::max(largest_quadratic, std::abs(q));
    s.fluid.v[i] = U + G * s.fluid.x[i] + q * Vec3(1, -1, 0.5);
  }
  const auto v_quadratic = s.fluid.v;
  filter(quadratic_only);
  EXPECT_LT(worst_change(v_quadratic), 1e-12 * (1 + largest_quadratic));
  s.fluid.v = v_quadratic;
  filter(blend);
  EXPECT_GT(worst_change(v_quadratic), 0.0) << "the linear part sees the curvature";
  EXPECT_LT(worst_change(v_quadratic), blend.linear * 1.5 * largest_quadratic);

  double before = 0, after = 0;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    const Vec3 x = s.fluid.x[i] / s.d0;
    const int parity = (static_cast<int>(x.x()) + static_cast<int>(x.y()) + static_cast<int>(x.z())) % 2;
    s.fluid.v[i] = s.fluid.surface[i] ? Vec3(0, 0, parity ? 1.0 : -1.0) : Vec3::Zero();
    before += s.fluid.v[i].squaredNorm();
  }
  filter(blend);
  for (std::size_t i = 0; i < s.fluid.size(); ++i) after += s.fluid.v[i].squaredNorm();
  EXPECT_LT(std::sqrt(after / before), 1.0 - 0.5 * (blend.quadratic + blend.linear));
}

// A nozzle's lip: a lattice column of radius R = 6 d0 inside a wall tube (3 layers, z > 0) and free
// below it (z < 0). Just below the lip (0 > z > -2 d0) the surface is the same cylinder as further
// down, so the azimuthal curvature 1/R is there too. Reference: the same column's P_L 4-7 d0 below the
// exit, away from the lip and from the column's lower end; the lip band must read it within 35 %
// with the liquid's own normals (curvature_normals = "liquid"). With the walls counted as liquid in
// the normal (the position method's default) it turns towards the tip's face there: measured 0.55 against 1.19 (both printed).
TEST(SurfaceTension, TheLipOfANozzleKeepsTheAzimuthalCurvature) {
  const double gamma = 0.0728, R = 6.0;
  State s = test::empty_state();
  for (int i = -10; i < 10; ++i)
    for (int j = -10; j < 10; ++j)
      for (int k = -10; k < 10; ++k) {
        const Vec3 x(i + 0.5, j + 0.5, k + 0.5);
        const double r = std::hypot(x.x(), x.y());
        if (r < R) s.fluid.add(s.d0 * x, Vec3::Zero(), s.next_id++);
        else if (r < R + 3 && x.z() > 0) s.walls.add(s.d0 * x);
      }
  double band[2][2] = {{0, 0}, {0, 0}};  // [liquid normals?][lip, far]: mean P_L / (gamma / R)
  for (const bool liquid : {false, true}) {
    State t = s;
    Neighbours nb(t, kSkinRatio * t.d0);
    nb.build(t);
    detect_surface(t, nb);
    compute_density(t, nb);
    SurfaceTension st(gamma, 0.5, 2, VelocityFilter{}, liquid);
    st.prepare(t, nb);
    double sum[2] = {0, 0};
    int count[2] = {0, 0};
    for (std::size_t i = 0; i < t.fluid.size(); ++i) {
      const double z = t.fluid.x[i].z() / t.d0, P = st.laplace_pressure()[i];
      if (!t.fluid.surface[i] || std::hypot(t.fluid.x[i].x(), t.fluid.x[i].y()) < (R - 1.5) * t.d0) continue;
      const int b = z < 0 && z > -2 ? 0 : (z < -4 && z > -7 ? 1 : -1);
      if (b < 0) continue;
      sum[b] += P;
      ++count[b];
    }
    for (int b : {0, 1}) {
      ASSERT_GT(count[b], 20) << b;
      band[liquid][b] = sum[b] / count[b] / (gamma / (R * t.d0));
    }
    std::printf("lip of a R = 6 d0 nozzle, %s normals: P_L / (gamma/R) %.2f just below the lip, %.2f 4-7 d0 below\n",
                liquid ? "liquid" : "liquid-and-wall", band[liquid][0], band[liquid][1]);
  }
  EXPECT_NEAR(band[1][1], 1.0, 0.2) << "the column's own P_L (the cylinder test's tolerance)";
  EXPECT_NEAR(band[1][0] / band[1][1], 1.0, 0.35);
}
