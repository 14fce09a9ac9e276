// The pressure method's parts (incompressibility.method = "pressure"), each against an exact
// reference:
//  * its gradient G and divergence D are exact for linear fields, inside a jittered block and where the
//    free surface cuts the support (reference: the field's own gradient; 1e-5 relative, the support
//    pairs are single precision);
//  * the stabiliser S is zero for a linear field on a jittered block and for a quadratic one on a lattice
//    (the trapezoidal rule is exact there; 1e-6 of the compact Laplacian's size), and holds a
//    particle-scale oscillation: -alpha S (-1)^(i+j+k) = c psi, c > 1/d0^2;
//  * one projection of a free block's expansion plus a rotation and a translation removes the expansion
//    inside and keeps the rest (reference: the interior's least-squares velocity gradient, as for the rate
//    projection: divergence below a tenth of the initial, the spin within 2 %, the mean velocity within
//    1e-9 m/s);
//  * the surface velocity extension reproduces a linear field at the surface particles of a ball (1e-9 m/s),
//    and next to a wall removes only the motion into the wall;
//  * the particle shift keeps a surface particle on the surface unless it has closed on a neighbour
//    below 0.8 d0: then it moves it apart along the normal too (reference: zero normal shift on a
//    lattice; a positive one, away from the neighbour, for the closed pair);
//  * the Taylor carry of one shifted particle gives a linear field's value at its new position to first
//    order (within 1 % of the change B dx);
//  * the boundary value: a uniform surface pressure stays uniform, and a surface particle without one
//    takes its neighbours' (exact); the twiced average keeps a smooth modulation to second order in the
//    plain average's loss and removes a particle-scale one (reference: the twiced response
//    1 - (1 - a^m)^2 against the plain a^m, measured on the same block), never leaving the range of
//    the values it filters.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "solver/core/kernel_correction.hpp"
#include "solver/core/surface.hpp"
#include "solver/incompressibility/density.hpp"
#include "solver/incompressibility/krylov.hpp"
#include "solver/incompressibility/particle_shifting.hpp"
#include "solver/incompressibility/pressure_operators.hpp"
#include "solver/incompressibility/surface_pressure.hpp"
#include "solver/incompressibility/surface_velocity.hpp"
#include "solver/incompressibility/surface_viscous_stress.hpp"
#include "solver/incompressibility/taylor_shift.hpp"
#include "tests/unit/lattice.hpp"

using namespace jetsph;

namespace {

struct Block {
  State s;
  Neighbours nb;
  PressureOperators ops;
  explicit Block(State state) : s(std::move(state)), nb(s, kSkinRatio * s.d0) {
    nb.build(s);
    detect_surface(s, nb);
    compute_density(s, nb);
    ops.prepare(s, nb, 1e-4, 1.0);
  }
};

Vec3 centroid(const State& s) {
  Vec3 c = Vec3::Zero();
  for (const auto& x : s.fluid.x) c += x;
  return c / static_cast<double>(s.fluid.size());
}

bool corrected(const PressureOperators& ops, std::size_t i) {
  return ops.correction()[i] != Eigen::Matrix3d::Identity();
}

}  // namespace

TEST(PressureOperators, GradientAndDivergenceAreExactForLinearFields) {
  Block b(test::lattice(9, false, 0.1, 5));
  const auto& s = b.s;
  const std::size_t n = s.fluid.size();
  const Vec3 grad(2.0, -1.0, 0.5), c(0.1, 0.2, -0.3);
  Eigen::Matrix3d B;
  B << 1.0, 0.5, -0.2, 0.3, -2.0, 0.1, 0.0, 0.4, 0.7;
  std::vector<double> psi(n), psi_w;
  std::vector<Vec3> u(n), g;
  for (std::size_t i = 0; i < n; ++i) {
    psi[i] = 3.0 + grad.dot(s.fluid.x[i]);
    u[i] = c + B * s.fluid.x[i];
  }
  b.ops.extrapolate(s, b.nb, psi, psi_w, false);
  b.ops.gradient(s, b.nb, psi, psi_w, g);
  std::vector<double> d;
  b.ops.constraint(s, b.nb, u, false, nullptr, nullptr, nullptr, d);
  double worst_g = 0, worst_d = 0;
  std::size_t checked = 0, surface = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!corrected(b.ops, i)) continue;
    worst_g = std::max(worst_g, (g[i] - grad).norm() / grad.norm());
    surface += s.fluid.surface[i];
    ++checked;
    if (b.ops.row(i)) worst_d = std::max(worst_d, std::abs(d[i] - B.trace()) / B.norm());
  }
  EXPECT_GT(checked, n * 9 / 10);
  EXPECT_GT(surface, 100u) << "surface particles are among those checked";
  EXPECT_LT(worst_g, 1e-5);
  EXPECT_LT(worst_d, 1e-5);
}

TEST(PressureOperators, StabiliserVanishesOnSmoothFieldsAndHoldsParticleScaleOnes) {
  // Linear psi on a jittered periodic block: zero. Quadratic psi on the lattice: zero. The checkerboard
  // (-1)^(i+j+k): the compact Laplacian, -c psi_i with c > 0 of the size of sum_j w_ij.
  for (const double jitter : {0.1, 0.0}) {
    Block b(test::lattice(10, true, jitter, 2));
    const auto& s = b.s;
    const std::size_t n = s.fluid.size();
    std::vector<Vec3> zero(n, Vec3::Zero()), g;
    std::vector<double> psi(n), psi_w, d;
    const Vec3 x0 = centroid(s);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 x = s.box.minimum_image(s.fluid.x[i] - x0);
      psi[i] = jitter > 0 ? 1.0 + x.dot(Vec3(1, 2, 3)) / s.d0 : 0.5 * (x.x() * x.x() - 2 * x.y() * x.y()) / (s.d0 * s.d0);
    }
    b.ops.gradient(s, b.nb, psi, psi_w, g);
    b.ops.constraint(s, b.nb, zero, false, &psi, &g, &psi_w, d);
    // The stabiliser of a field of size 1 varying over d0 is of order V sum_j w_ij ~ 1/d0^2.
    const double scale = 1.0 / (s.d0 * s.d0);
    double worst = 0;
    for (std::size_t i = 0; i < n; ++i) {
      // Periodic wrap breaks the smooth field at the box edge: only particles away from it.
      const Vec3 x = s.box.minimum_image(s.fluid.x[i] - x0);
      if (x.cwiseAbs().maxCoeff() > 1.2 * s.d0) continue;
      worst = std::max(worst, std::abs(d[i]) / scale);
    }
    EXPECT_LT(worst, 1e-6) << (jitter > 0 ? "linear field, jittered" : "quadratic field, lattice");
  }
  Block b(test::lattice(10, true));
  const auto& s = b.s;
  const std::size_t n = s.fluid.size();
  std::vector<Vec3> zero(n, Vec3::Zero()), g;
  std::vector<double> psi(n), psi_w, d;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 k = (s.fluid.x[i] / s.d0).array().floor();
    psi[i] = (static_cast<long>(k.sum()) % 2 == 0) ? 1.0 : -1.0;
  }
  b.ops.gradient(s, b.nb, psi, psi_w, g);
  b.ops.constraint(s, b.nb, zero, false, &psi, &g, &psi_w, d);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_LT(g[i].norm(), 1e-6 / s.d0) << "G does not see the checkerboard";
    ASSERT_GT(d[i] * psi[i], 1.0 / (s.d0 * s.d0)) << "the stabiliser holds it: particle " << i;
  }
}

TEST(PressureOperators, OneProjectionRemovesAnExpansionAndKeepsARotation) {
  // The method's solve on a free block (surface psi = 0): v* = U + omega x r + e r.
  Block b(test::lattice(14, false));
  auto& s = b.s;
  const std::size_t n = s.fluid.size();
  const Vec3 c = centroid(s), U(0.01, -0.02, 0.005), omega(0, 0, 10.0);
  const double e = 5.0, dt = 1e-4;
  for (std::size_t i = 0; i < n; ++i) s.fluid.v[i] = U + omega.cross(s.fluid.x[i] - c) + e * (s.fluid.x[i] - c);
  b.ops.prepare(s, b.nb, dt, 1.0);
  std::vector<double> psi(n, 0.0), psi_w, r, x(n, 0.0), y;
  std::vector<Vec3> g;
  b.ops.gradient(s, b.nb, psi, psi_w, g);
  b.ops.constraint(s, b.nb, s.fluid.v, true, &psi, &g, &psi_w, r);
  for (auto& v : r) v *= dt;
  Krylov krylov;
  PressureWork work;
  const LinearOperator A = [&](const std::vector<double>& xx, std::vector<double>& yy) {
    b.ops.apply(s, b.nb, xx, yy, work);
  };
  const KrylovResult k = krylov.gmres(A, b.ops.diagonal(), x, r, 1e-8, 500);  // the method's default solver
  ASSERT_TRUE(k.converged) << k.residual;
  for (std::size_t i = 0; i < n; ++i) psi[i] = b.ops.row(i) ? x[i] : 0.0;
  b.ops.gradient(s, b.nb, psi, psi_w, g);
  Vec3 mean = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    s.fluid.v[i] -= g[i];
    mean += s.fluid.v[i] / static_cast<double>(n);
  }
  // Inside (neither surface nor near-surface particles): every row's divergence below 1 % of the 15 1/s
  // removed (measured 0.07 1/s; the rows next to the surface keep more: the stabiliser is not exact
  // there, docs/known-weaknesses.md), and the least-squares linear fit keeps the rotation.
  std::vector<double> D;
  b.ops.constraint(s, b.nb, s.fluid.v, true, nullptr, nullptr, nullptr, D);
  std::vector<std::size_t> in;
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!s.fluid.surface[i] && !s.fluid.near_surface[i]) {
      in.push_back(i);
      worst = std::max(worst, std::abs(D[i]));
    }
  EXPECT_LT(worst, 0.01 * 3 * e) << "divergence left inside [1/s]";
  Eigen::MatrixXd X(in.size(), 4), Y(in.size(), 3);
  for (std::size_t q = 0; q < in.size(); ++q) {
    X.row(q) << 1.0, (s.fluid.x[in[q]] - c).transpose();
    Y.row(q) = s.fluid.v[in[q]].transpose();
  }
  const Eigen::Matrix3d Bfit = X.colPivHouseholderQr().solve(Y).bottomRows(3).transpose();
  EXPECT_NEAR(0.5 * (Bfit(1, 0) - Bfit(0, 1)), omega.z(), 0.02 * omega.z()) << "the rotation is kept";
  EXPECT_LT((mean - U).norm(), 1e-9) << "a symmetric expansion does not move the block";
}

namespace {
// A jittered lattice ball, R = 6 d0: a surface without edges or corners (there a neighbour's
// interior support is an eighth of a sphere and carries no correction).
State jittered_ball() {
  State ball = test::empty_state();
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int i = -7; i <= 7; ++i)
    for (int j = -7; j <= 7; ++j)
      for (int k = -7; k <= 7; ++k) {
        const Vec3 x = ball.d0 * Vec3(i + u(gen), j + u(gen), k + u(gen));
        if (x.norm() < 6 * ball.d0) ball.fluid.add(x, Vec3::Zero(), ball.next_id++);
      }
  return ball;
}

Vec3 linear_field(const Vec3& x) {
  Eigen::Matrix3d B;
  B << 0.0, 2.0, 1.0, -2.0, 0.5, 0.0, 0.3, 0.0, -0.5;
  return Vec3(0.05, 0.0, -0.1) + B * x;
}
}  // namespace

TEST(SurfaceVelocity, ExtendsALinearFieldToTheSurface) {
  Block b(jittered_ball());
  auto& s = b.s;
  std::size_t surface = 0;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    s.fluid.v[i] = s.fluid.surface[i] ? Vec3(9, 9, 9) : linear_field(s.fluid.x[i]);
    surface += s.fluid.surface[i];
  }
  ASSERT_GT(surface, 300u);
  SurfaceVelocity sv(SurfaceVelocityForm::extension);
  sv.apply(s, b.nb);
  for (std::size_t i = 0; i < s.fluid.size(); ++i)
    EXPECT_LT((s.fluid.v[i] - linear_field(s.fluid.x[i])).norm(), 1e-9) << i << " surface " << int(s.fluid.surface[i]);
}

// The exchange on the same ball (surface_velocity.hpp): a linear field everywhere is left as it is
// (to round-off); a linear field beneath a surface whose velocities carry random deviations
// delta_s: each deviation keeps its direction and shrinks by a factor in [1 - theta, 1) (the liquid
// beneath is linear, so every target e_sj is the field at x_s), and the sum of the velocities, the
// momentum, is unchanged to round-off (the liquid beneath takes what the surface loses). The pairs'
// offsets are single precision: the factors within 1e-6.
TEST(SurfaceVelocity, TheExchangeKeepsALinearFieldAndTheMomentumAndRelaxesTheSurface) {
  Block b(jittered_ball());
  auto& s = b.s;
  auto& v = s.fluid.v;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) v[i] = linear_field(s.fluid.x[i]);
  SurfaceVelocity sv(SurfaceVelocityForm::exchange);
  sv.apply(s, b.nb);
  for (std::size_t i = 0; i < s.fluid.size(); ++i) EXPECT_LT((v[i] - linear_field(s.fluid.x[i])).norm(), 1e-9) << i;

  std::mt19937 gen(3);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<Vec3> delta(s.fluid.size(), Vec3::Zero());
  Vec3 before = Vec3::Zero();
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    if (s.fluid.surface[i]) delta[i] = Vec3(noise(gen), noise(gen), noise(gen));
    v[i] = linear_field(s.fluid.x[i]) + delta[i];
    before += v[i];
  }
  sv.apply(s, b.nb);
  Vec3 after = Vec3::Zero();
  int relaxed = 0;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    after += v[i];
    if (!s.fluid.surface[i]) continue;
    const Vec3 left = v[i] - linear_field(s.fluid.x[i]);
    const double factor = left.dot(delta[i]) / delta[i].squaredNorm();
    EXPECT_LT((left - factor * delta[i]).norm(), 1e-6 * delta[i].norm()) << i << ": the deviation turned";
    EXPECT_GE(factor, 1 - SurfaceVelocity::kExchange - 1e-6) << i;
    EXPECT_LT(factor, 1.0) << i;
    relaxed += factor < 1 - 0.5 * SurfaceVelocity::kExchange;
  }
  EXPECT_LT((after - before).norm(), 1e-12 * static_cast<double>(s.fluid.size())) << "momentum";
  EXPECT_GT(relaxed, 100) << "most surface particles move a good part of the way";
}

TEST(TaylorShift, CarriesALinearFieldToTheShiftedPosition) {
  Block b(test::lattice(8, false, 0.05, 9));
  auto& s = b.s;
  Eigen::Matrix3d B;
  B << 1.0, -1.0, 0.0, 2.0, 0.0, 0.5, 0.0, 1.0, -1.0;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) s.fluid.v[i] = B * s.fluid.x[i];
  const std::size_t i = s.fluid.size() / 2;  // an interior particle
  std::vector<Vec3> dx(s.fluid.size(), Vec3::Zero()), scratch;
  dx[i] = Vec3(0.05, -0.03, 0.02) * s.d0;
  s.fluid.x[i] += dx[i];
  b.nb.refresh(s);
  carry_velocity(s, b.nb, dx, scratch);
  // The carry is the first Taylor term, with the velocities of the old position and the pairs of the new
  // one: the remainder is second order in dx (measured 0.4 % of |B dx| at |dx| = 0.06 d0).
  EXPECT_LT((s.fluid.v[i] - B * s.fluid.x[i]).norm(), 0.01 * (B * dx[i]).norm());
  EXPECT_EQ(s.fluid.v[0], B * s.fluid.x[0]) << "an unshifted particle is untouched";
}

TEST(SurfacePressure, UniformStaysUniformAndAMissingValueIsFilled) {
  Block b(test::lattice(10, false));
  const auto& s = b.s;
  const std::size_t n = s.fluid.size();
  std::vector<double> PL(n, 0.0), p;
  SurfacePressureWork scratch;
  std::size_t hole = n;
  for (std::size_t i = 0; i < n; ++i) {
    if (!s.fluid.surface[i]) continue;
    if (hole == n) {
      hole = i;  // this one has no value of its own
      continue;
    }
    PL[i] = 146.0;
  }
  surface_boundary_pressure(s, b.nb, b.ops.rows(), &PL, 2, false, p, scratch);
  for (std::size_t i = 0; i < n; ++i)
    if (s.fluid.surface[i]) EXPECT_NEAR(p[i], 146.0, 1e-12) << i;
  surface_boundary_pressure(s, b.nb, b.ops.rows(), &PL, 2, true, p, scratch);
  for (std::size_t i = 0; i < n; ++i) {
    if (s.fluid.surface[i]) EXPECT_NEAR(p[i], 146.0, 1e-12) << i;
    else if (b.ops.row(i)) EXPECT_EQ(p[i], 0.0);
  }
  EXPECT_NEAR(p[hole], 146.0, 1e-12);
}

// A smooth modulation of the surface pressure (cos of x over 60 d0) plus a particle-scale one ((-1)^(ix+iy+iz))
// on a 16^3 lattice block: the twiced average (m = 6) keeps the smooth part, which the plain 6-fold
// average lowers by 1.5 % (measured: off by 0.15 of the amplitude 10 at the face's centre), to second
// order in that loss (measured 0.1 %), and removes the particle-scale part, at the particles of the top face's centre
// (away from its edges, where the average is one-sided).
TEST(SurfacePressure, TheTwicedAverageKeepsASmoothModulationAndRemovesParticleScaleNoise) {
  Block b(test::lattice(16, false));
  const auto& s = b.s;
  const std::size_t n = s.fluid.size();
  const double d0 = s.d0, k = 2 * std::numbers::pi / (60 * d0);
  Eigen::AlignedBox3d box;
  for (const auto& x : s.fluid.x) box.extend(x);
  auto smooth = [&](const Vec3& x) { return 100.0 + 10.0 * std::cos(k * (x.x() - box.min().x())); };
  auto parity = [&](const Vec3& x) {
    const Vec3 q = (x - box.min()) / d0;
    return (std::lround(q.x()) + std::lround(q.y()) + std::lround(q.z())) % 2 == 0 ? 1.0 : -1.0;
  };
  std::vector<double> smooth_only(n, 0.0), noisy(n, 0.0), p;
  SurfacePressureWork scratch;
  for (std::size_t i = 0; i < n; ++i)
    if (s.fluid.surface[i]) smooth_only[i] = smooth(s.fluid.x[i]), noisy[i] = smooth_only[i] + 5.0 * parity(s.fluid.x[i]);
  std::vector<double> twiced6;
  surface_boundary_pressure(s, b.nb, b.ops.rows(), &smooth_only, 6, true, twiced6, scratch);
  std::vector<double> average6;
  surface_boundary_pressure(s, b.nb, b.ops.rows(), &smooth_only, 6, false, average6, scratch);
  surface_boundary_pressure(s, b.nb, b.ops.rows(), &noisy, 6, true, p, scratch);
  int checked = 0;
  double worst_twiced = 0, worst_average = 0, worst_noise = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = s.fluid.x[i];
    const bool centre = x.z() > box.max().z() - 0.1 * d0 && std::abs(x.x() - box.center().x()) < 2.6 * d0 &&
                        std::abs(x.y() - box.center().y()) < 2.6 * d0;
    if (!centre) continue;
    ++checked;
    worst_twiced = std::max(worst_twiced, std::abs(twiced6[i] - smooth(x)));
    worst_average = std::max(worst_average, std::abs(average6[i] - smooth(x)));
    worst_noise = std::max(worst_noise, std::abs(p[i] - twiced6[i]));
  }
  ASSERT_GE(checked, 16);
  // Nowhere does the twiced filter leave the range of the values it filters over a particle and its
  // surface neighbours (its bound: the correction may not overshoot the data).
  const SupportPairs& P = b.nb.support();
  for (std::size_t i = 0; i < n; ++i) {
    if (!s.fluid.surface[i]) continue;
    double lo = noisy[i], hi = noisy[i];
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k)
      if (s.fluid.surface[P.j(k)]) lo = std::min(lo, noisy[P.j(k)]), hi = std::max(hi, noisy[P.j(k)]);
    EXPECT_GE(p[i], lo - 1e-12) << i;
    EXPECT_LE(p[i], hi + 1e-12) << i;
  }
  // The smooth part: within 1 % of its modulation's amplitude (10); the plain average is off by 1.5 %.
  EXPECT_LT(worst_twiced, 0.1) << "twiced average of a smooth modulation";
  EXPECT_GT(worst_average, worst_twiced) << "the plain average loses more of it";
  // The particle-scale part (amplitude 5): what is left is below 1 % of it.
  EXPECT_LT(worst_noise, 0.05) << "particle-scale modulation left";
}

// A x = b for the non-symmetric tridiagonal A = tridiag(-1.2, 2.5, -0.8), n = 200, b = A x_true
// (x_true smooth plus a ramp), with its Jacobi diagonal.
struct Tridiagonal {
  std::size_t n = 200;
  std::vector<double> xt, b, diag;
  LinearOperator A;
  Tridiagonal() : xt(n), diag(n, 2.5) {
    for (std::size_t i = 0; i < n; ++i) xt[i] = std::sin(0.1 * static_cast<double>(i)) + 0.01 * static_cast<double>(i);
    A = [m = n](const std::vector<double>& x, std::vector<double>& y) {
      y.resize(m);
      for (std::size_t i = 0; i < m; ++i)
        y[i] = 2.5 * x[i] - (i > 0 ? 1.2 * x[i - 1] : 0.0) - (i + 1 < m ? 0.8 * x[i + 1] : 0.0);
    };
    A(xt, b);
  }
};

TEST(Krylov, GmresSolvesAKnownSystemWithItsTrueResidualAndFewerProductsThanBicgstab) {
  // Both methods converge on the tridiagonal system; GMRES's residual is the 2-norm minimum over the
  // space its products span, so it needs no more products than BiCGSTAB.
  const Tridiagonal t;
  const std::size_t n = t.n;
  const std::vector<double>&xt = t.xt, &b = t.b, &diag = t.diag;
  const LinearOperator& A = t.A;
  Krylov krylov;
  std::vector<double> x(n, 0.0), r = b;
  const KrylovResult g = krylov.gmres(A, diag, x, r, 1e-10, 1000);
  ASSERT_TRUE(g.converged) << g.residual;
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(x[i], xt[i], 1e-8);
  // The residual it returns is b - A x (formed from the basis, not by a product): to round-off.
  std::vector<double> Ax;
  A(x, Ax);
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, std::abs(b[i] - Ax[i] - r[i]));
  EXPECT_LT(worst, 1e-12);
  EXPECT_LE(max_abs(r), 1e-10);
  EXPECT_GT(g.products, Krylov::kRestart) << "the case restarts at least once";
  std::vector<double> xb(n, 0.0), rb = b;
  const KrylovResult bi = krylov.bicgstab(A, diag, xb, rb, 1e-10, 1000);
  ASSERT_TRUE(bi.converged);
  EXPECT_LE(g.products, bi.products) << "GMRES " << g.products << ", BiCGSTAB " << bi.products;
  // A product budget too small: not converged, the iterate still better than the start.
  std::vector<double> x2(n, 0.0), r2 = b;
  const KrylovResult few = krylov.gmres(A, diag, x2, r2, 1e-10, 5);
  EXPECT_FALSE(few.converged);
  EXPECT_EQ(few.products, 5);
  EXPECT_LT(std::sqrt(block_dot(r2, r2)), std::sqrt(block_dot(b, b)));
}

TEST(Krylov, SolvesAKnownSystemAndSumsTheSameForAnyThreadCount) {
  const Tridiagonal t;
  const std::size_t n = t.n;
  const std::vector<double>&xt = t.xt, &diag = t.diag;
  std::vector<double> b = t.b;
  const LinearOperator& A = t.A;
  std::vector<double> x(n, 0.0), r = b;
  Krylov krylov;
  const KrylovResult k = krylov.bicgstab(A, diag, x, r, 1e-10, 1000);
  ASSERT_TRUE(k.converged);
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(x[i], xt[i], 1e-8);
  // The symmetric part for CG: tridiag(-1, 2.5, -1).
  const LinearOperator S = [&](const std::vector<double>& xx, std::vector<double>& y) {
    y.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      y[i] = 2.5 * xx[i] - (i > 0 ? xx[i - 1] : 0.0) - (i + 1 < n ? xx[i + 1] : 0.0);
  };
  S(xt, b);
  std::fill(x.begin(), x.end(), 0.0);
  r = b;
  ASSERT_TRUE(krylov.conjugate_gradients(S, diag, x, r, 1e-10, 1000).converged);
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(x[i], xt[i], 1e-8);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> p(100003), q(100003);
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = u(gen), q[i] = u(gen);
  omp_set_num_threads(1);
  const double one = block_dot(p, q);
  omp_set_num_threads(2);
  EXPECT_EQ(block_dot(p, q), one) << "the same bits for 1 and 2 threads";
}

TEST(ParticleShift, MovesASurfaceParticleAlongTheNormalOnlyWhereItHasClosedOnANeighbour) {
  // A 10^3 block whose top face is a free surface, deforming (v = B x, so the speed scale is not
  // zero); the particle at the centre of the top face, on the lattice and then 0.3 d0 closer to the
  // one below it (0.7 d0 < kClosePair d0).
  auto normal_shift = [](double drop) {
    State s = test::lattice(10, false);
    const std::size_t top = (5 * 10 + 5) * 10 + 9;  // i = j = 5, k = 9
    s.fluid.x[top].z() -= drop * s.d0;
    Eigen::Matrix3d B;
    B << 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;  // a shear, 1 1/s
    for (std::size_t i = 0; i < s.fluid.size(); ++i) s.fluid.v[i] = B * s.fluid.x[i];
    Neighbours nb(s, kSkinRatio * s.d0);
    nb.build(s);
    detect_surface(s, nb);
    EXPECT_TRUE(s.fluid.surface[top]);
    std::vector<Vec3> dx;
    particle_shift(s, nb, 1e-3, 1.0, dx);
    return s.fluid.n[top].dot(dx[top]) / s.d0;
  };
  EXPECT_NEAR(normal_shift(0.0), 0.0, 1e-12) << "on the lattice the surface does not move";
  EXPECT_GT(normal_shift(0.3), 1e-9) << "the closed pair is pushed apart along the normal";
}

// A thread two particles thick (2 x 2 x 20, every particle at the surface, none with liquid beneath):
// the exchange moves its particles towards their neighbours' velocities in pairs, so random
// velocities keep their sum (the momentum, to round-off) and lose part of their scatter about it.
TEST(SurfaceVelocity, TheExchangeSmoothsAThreadAndKeepsItsMomentum) {
  State thread = test::empty_state();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 20; ++k) thread.fluid.add(thread.d0 * Vec3(i, j, k), Vec3::Zero(), thread.next_id++);
  Block b(std::move(thread));
  auto& f = b.s.fluid;
  std::mt19937 gen(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  Vec3 before = Vec3::Zero();
  for (std::size_t i = 0; i < f.size(); ++i) {
    ASSERT_TRUE(f.surface[i]) << i;
    f.v[i] = Vec3(noise(gen), noise(gen), noise(gen));
    before += f.v[i];
  }
  auto scatter = [&] {
    const Vec3 mean = before / static_cast<double>(f.size());
    double sum = 0;
    for (const auto& v : f.v) sum += (v - mean).squaredNorm();
    return sum;
  };
  const double scatter_before = scatter();
  SurfaceVelocity(SurfaceVelocityForm::exchange).apply(b.s, b.nb);
  Vec3 after = Vec3::Zero();
  for (const auto& v : f.v) after += v;
  EXPECT_LT((after - before).norm(), 1e-14 * static_cast<double>(f.size()));
  EXPECT_LT(scatter(), 0.8 * scatter_before);
}

TEST(SurfaceVelocity, ASurfaceParticleNextToAWallLosesOnlyItsMotionIntoTheWall) {
  // A 6 x 10 x 6 lattice block with a free top face, beside a fixed wall of three layers at x < 0 that
  // reaches three layers past the block in y and z (so that, for a particle at the middle of the
  // face, the walls in its support lie symmetrically in y and z: n = +x). A uniform velocity towards
  // the wall, extended (or exchanged) to the surface particles of the face's middle that have walls in their support,
  // loses its x component (reference 0; single-precision pairs: within 1e-6; without the condition it
  // stays about -1); one away from the wall is not cut (x component above 0.9: the no-slip wall's
  // share of the liquid's velocity gradient changes it by up to 5 %, measured).
  auto touching_x = [](const Vec3& u, SurfaceVelocityForm form) {
    State s = test::empty_state();
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 10; ++j)
        for (int k = 0; k < 6; ++k) s.fluid.add(s.d0 * Vec3(i + 0.5, j + 0.5, k + 0.5), u, s.next_id++);
    for (int i = -3; i < 0; ++i)
      for (int j = -3; j < 13; ++j)
        for (int k = -3; k < 9; ++k) s.walls.add(s.d0 * Vec3(i + 0.5, j + 0.5, k + 0.5));
    Block b(std::move(s));
    SurfaceVelocity sv(form);
    sv.apply(b.s, b.nb);
    std::vector<double> vx;
    const SupportPairs& P = b.nb.support();
    for (std::size_t i = 0; i < b.s.fluid.size(); ++i) {
      const Vec3& x = b.s.fluid.x[i];
      const bool middle = x.y() > 3 * b.s.d0 && x.y() < 7 * b.s.d0 && x.z() > 5 * b.s.d0;
      if (b.s.fluid.surface[i] && middle && P.wall_end(i) > P.wall_begin(i)) vx.push_back(b.s.fluid.v[i].x());
    }
    return vx;
  };
  for (const auto form : {SurfaceVelocityForm::extension, SurfaceVelocityForm::exchange}) {
    const std::vector<double> towards = touching_x(Vec3(-1, 0, 0), form), away = touching_x(Vec3(1, 0, 0), form);
    ASSERT_FALSE(towards.empty());
    for (const double vx : towards) EXPECT_NEAR(vx, 0.0, 1e-6);
    for (const double vx : away) EXPECT_GT(vx, 0.9);
  }
}

// The viscous normal stress of the free surface (surface_viscous_stress.hpp) on a 10^3 lattice block
// moving in the linear, divergence-free field v = G x, G = [[1, 0.3, 0], [0.3, 1, 0], [0, 0, -2]] s^-1:
// every surface particle's value is the given one plus 2 mu n.G.n exactly (the kernel-corrected
// gradient is exact for a linear field also where the free surface cuts the support; floats in the
// pair lists: within 1e-4 of 2 mu |G|), interior particles keep theirs. The eight corners, whose
// moment is too near singular for the correction (kernel_correction.hpp), read the uncorrected sum.
TEST(SurfaceViscousStress, AddsTwiceMuTimesTheNormalStrainRateOfALinearField) {
  Block b(test::lattice(10, false));
  auto& s = b.s;
  s.mu = 1e-3;
  Eigen::Matrix3d G;
  G << 1, 0.3, 0, 0.3, 1, 0, 0, 0, -2;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) s.fluid.v[i] = G * s.fluid.x[i];
  const std::vector<double> given(s.fluid.size(), 146.0);
  std::vector<double> p;
  add_surface_viscous_stress(s, b.nb, b.ops.correction(), &given, p);
  std::size_t surface = 0, uncorrected = 0;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    const Vec3 n = s.fluid.n[i];
    if (s.fluid.surface[i] && !corrected(b.ops, i)) {
      ++uncorrected;
      continue;
    }
    const double expected = 146.0 + (s.fluid.surface[i] ? 2 * s.mu * n.dot(G * n) : 0.0);
    EXPECT_NEAR(p[i], expected, 1e-4 * 2 * s.mu * 2.0) << i;
    surface += s.fluid.surface[i];
  }
  EXPECT_GT(surface, 400u);
  EXPECT_LE(uncorrected, 8u);
}
