#include "solver/effects/surface_tension.hpp"

#include "solver/core/kernel_correction.hpp"
#include "solver/effects/surface_velocity_filter.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace jetsph {

SurfaceTension::SurfaceTension(double gamma, double capillary_factor, int plane_pairs, VelocityFilter velocity_filter,
                               bool liquid_normals)
    : gamma_(gamma), capillary_factor_(capillary_factor), plane_pairs_(plane_pairs), velocity_filter_(velocity_filter),
      liquid_normals_(liquid_normals) {}

// The raw normal of the curvature: the surface detection's (surface.hpp: over fluid and wall
// neighbours), or, with liquid_normals, for a surface particle with walls in its support the
// weighted centre's over its liquid neighbours alone, n_i = -s_i / |s_i|, s_i = sum_j W_ij x_ji /
// sum_j W_ij. A wall is solid, not liquid: counted as liquid it turns the normal of the surface that
// leaves its edge towards the wall's face (at a nozzle's lip, downwards, along the tip's face), and
// the azimuthal curvature there vanishes (measured, R = 5 d0 jet: P_L from -0.2 to 0.65 gamma/R
// within 1.5 d0 below the exit against 1.0 further down; with the liquid's normals 0.6-0.8).
const std::vector<Vec3>& SurfaceTension::raw_normals(const State& s, const Neighbours& nb) {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  if (!liquid_normals_ || s.walls.size() == 0) return f.n;
  n_raw_.assign(f.n.begin(), f.n.end());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f.surface[i] || f.n[i].squaredNorm() == 0.0 || P.wall_begin(i) == P.wall_end(i)) continue;
    Vec3 shift = Vec3::Zero();  // sum_j W_ij (x_j - x_i), liquid neighbours only
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) shift -= P.W(k) * P.x(k);
    const double len = shift.norm();
    if (len > 0) n_raw_[i] = -shift / len;
  }
  return n_raw_;
}

namespace {
// Any unit vector orthogonal to n.
Vec3 tangent_of(const Vec3& n) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return n.cross(helper).normalized();
}

std::pair<Vec3, Vec3> arbitrary_tangents(const Vec3& n) {
  const Vec3 t1 = tangent_of(n);
  return {t1, n.cross(t1)};
}
}  // namespace

// The principal directions of the surface at i: the eigenvectors of the shape operator S, the
// weighted least-squares fit of the smoothed normals' tangential part against the tangential
// offsets of the surface neighbours, n_j,t = S x_ji,t (symmetrised). On a cylinder or a sphere the
// normal-line estimate of each plane is then exact for exact normals, whatever the particles'
// arrangement along the surface; in a plane at 45 degrees to the axis of a cylinder it is not,
// and axial strain biases it (measured with radial normals on lattice columns: the 1/r part of
// P_L responded 68 % of the theory with 45-degree planes, 91 % in the principal planes).
// Falls back to an arbitrary tangent where the neighbours do not span the tangent plane.
// Used with plane_pairs = 1, an option: in motion it grows a coarse column closer to Rayleigh's
// rate than two pairs but stalls the 6 d0 column at x = 0.45 (docs/known-weaknesses.md).
std::pair<Vec3, Vec3> SurfaceTension::principal_tangents(const SupportPairs& P, std::size_t i) const {
  const Vec3& ni = n_smooth_[i];
  Vec3 t1 = tangent_of(ni);
  const Vec3 t2 = ni.cross(t1);
  Eigen::Matrix2d M = Eigen::Matrix2d::Zero(), N = Eigen::Matrix2d::Zero();
  for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
    const std::uint32_t j = P.j(k);
    const Vec3& nj = n_smooth_[j];
    if (nj.squaredNorm() == 0.0) continue;
    const Vec3 xji = -P.x(k);
    const double w = P.W(k);
    const Eigen::Vector2d u(xji.dot(t1), xji.dot(t2)), dn(nj.dot(t1), nj.dot(t2));
    M += w * u * u.transpose();
    N += w * dn * u.transpose();
  }
  const double det = M.determinant(), tr = M.trace();
  if (!(det > 1e-3 * tr * tr)) return {t1, t2};
  Eigen::Matrix2d S = N * M.inverse();
  S = 0.5 * (S + S.transpose()).eval();
  const double theta = 0.5 * std::atan2(2 * S(0, 1), S(0, 0) - S(1, 1));
  const Vec3 e1 = std::cos(theta) * t1 + std::sin(theta) * t2;
  return {e1, ni.cross(e1)};
}

// The paper's estimate (eqs. 2-3): principal curvatures A +- sqrt(B^2 + C^2) of kappa(phi) = A + B cos 2phi
// + C sin 2phi fitted to the normal-line curvature of each plane.
std::array<double, 2> SurfaceTension::plane_curvatures(const SupportPairs& P, std::size_t i, double h) const {
  const Vec3& ni = n_smooth_[i];
  // Planes through n_i at angles pi p / (2 pairs) around it: pairs = 1 is the paper's two
  // orthogonal planes, laid along the principal directions; by Euler's theorem every orthogonal pair
  // has the same kappa_1 + kappa_2, so more pairs average the same quantity over more neighbours.
  const auto [e1, e2] = plane_pairs_ == 1 ? principal_tangents(P, i) : arbitrary_tangents(ni);
  // kappa(phi) = A + B cos 2phi + C sin 2phi (Euler), fitted by least squares: the angles are
  // equally spaced over [0, pi), so A, B and C decouple.
  double A = 0, B = 0, C = 0;
  const int planes = 2 * plane_pairs_;
  for (int p = 0; p < planes; ++p) {
    const double phi = std::numbers::pi * p / planes;
    const Vec3 tk = std::cos(phi) * e1 + std::sin(phi) * e2;
    const Vec3 plane_normal = ni.cross(tk);  // the plane contains n_i and t_k
    double num = 0, den = 0;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const Vec3& nj = n_smooth_[P.j(k)];
      if (nj.squaredNorm() == 0.0) continue;
      const Vec3 xji = -P.x(k);
      const double r = std::abs(xji.dot(plane_normal));
      if (r > h) continue;
      const double H = std::cos(std::numbers::pi * r / (2 * h));  // eq. 2
      const double sj = xji.dot(tk), zj = xji.dot(ni);
      double a = nj.dot(tk), b = nj.dot(ni);
      const double len = std::hypot(a, b);
      if (len == 0.0) continue;
      a /= len;
      b /= len;
      const double D = sj * b - zj * a;  // the normal lines through i and j cross at 1/kappa
      num += H * a * D;
      den += H * D * D;
    }
    const double kp = den > 0 ? num / den : 0.0;  // no surface neighbour in the plane: flat
    A += kp / planes;
    B += 2 * kp * std::cos(2 * phi) / planes;
    C += 2 * kp * std::sin(2 * phi) / planes;
  }
  if (planes == 2) {  // one pair (phi = 0, pi/2): B = (kappa_0 - kappa_90)/2, and C is unknown;
    B *= 0.5;         // its two planes are taken as the principal ones
    C = 0;
  }
  const double spread = std::hypot(B, C);
  return {A + spread, A - spread};
}

void SurfaceTension::prepare(State& s, const Neighbours& nb) {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const std::size_t n = f.size();
  n_smooth_.resize(n);
  kappa_.resize(n);
  area_ratio_.resize(n);
  PL_.resize(n);
  J_surface_.resize(n);
  const double h = s.kernel.h;
  const double kappa_max = 2.0 / s.d0;

  // 1. Smoothed normals.
  const std::vector<Vec3>& raw = raw_normals(s, nb);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    if (!f.surface[i] || f.n[i].squaredNorm() == 0.0) {
      n_smooth_[i] = Vec3::Zero();
      continue;
    }
    Vec3 sum = s.kernel.W(0.0) * raw[i];
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k)
      if (f.surface[P.j(k)]) sum += P.W(k) * raw[P.j(k)];
    const double len = sum.norm();
    n_smooth_[i] = len > 0 ? Vec3(sum / len) : Vec3::Zero();
  }

  // 2-3. Principal curvatures of the particle-centre surface, then of the liquid's surface.
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    kappa_[i] = 0;
    area_ratio_[i] = 1;
    if (n_smooth_[i].squaredNorm() == 0.0) continue;
    const std::array<double, 2> k12 = plane_curvatures(P, i, h);
    // Principal curvatures of the centre surface, then of the liquid's surface d0/2 further out:
    // kappa / (1 + kappa d0/2) along each principal direction (exact for a parallel surface; applied
    // to the curvature of each plane instead, it under-corrects a cylinder, whose 45-degree planes
    // see half its curvature: measured +14..19 % on the cos(kz) part of P_L of a lattice column).
    // Bounds: convex at most 2/d0 (a one-particle drop), concave at most 1/d0, where the parallel
    // surface d0/2 outside still exists (at -2/d0 it degenerates: 1 + kappa d0/2 = 0, measured as
    // NaN after a column's breakup).
    double sum = 0, J = 1;
    for (const double kc : k12) {
      const double k = std::clamp(kc, -0.5 * kappa_max, kappa_max);
      const double stretch = 1.0 + 0.5 * s.d0 * k;  // length ratio, liquid surface / centre surface
      sum += k / stretch;
      J *= stretch;
    }
    kappa_[i] = sum;     // 1/R1 + 1/R2 of the liquid surface
    area_ratio_[i] = J;  // its area per unit area of the centre surface
  }

  // P_L = gamma (1/R1 + 1/R2) and the area ratio, averaged over neighbouring surface particles.
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    PL_[i] = 0;
    J_surface_[i] = 0;
    if (n_smooth_[i].squaredNorm() == 0.0) continue;
    double sumW = s.kernel.W(0.0), sum = sumW * kappa_[i], sumJ = sumW * area_ratio_[i];
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (n_smooth_[j].squaredNorm() == 0.0) continue;
      const double W = P.W(k);
      sumW += W;
      sum += W * kappa_[j];
      sumJ += W * area_ratio_[j];
    }
    PL_[i] = gamma_ * sum / sumW;
    J_surface_[i] = std::min(sumJ / sumW, kMaxAreaRatio);
  }
  if (imposed_) bodies_.find(s, nb);  // the filter's bodies (accelerate() finds them otherwise)
}

void SurfaceTension::accelerate(State& s, const Neighbours& nb) {
  // The Laplace pressure as a pressure condition (paper §2.3: "modeled as the Laplace pressure").
  // psi_i = P_L averaged over the surface particles within the support of i (0 where there is
  // none) extends the surface value into the surface band, and the liquid feels
  //   a_i = -(1/rho0) grad psi_i,  grad psi_i = sum_j V_j (psi_j - psi_i) grad_i W_ij.
  // With the homogenisation holding pressure 0 on surface particles (they carry rho0), the total
  // pressure psi + p_projection takes the value P_L at the free surface: a Dirichlet condition. A
  // uniform P_L (static drop) then gives no force in the band at all, only a step where psi ends,
  // at the inner edge of the band, which full-support particles hold both ways. (Tried first and
  // measured: a traction on the flagged particles; the continuum surface force 2 P_L grad c,
  // whose push on the surface layer is only half-balanced because surface rows carry no pressure;
  // and the harmonic extension of P_L through the whole liquid, which removes that step, and with
  // it the compression that keeps the near-surface rows loaded: a static drop then swells 10 % in
  // 8 ms.)
  // The force is J grad psi, J the area ratio of the liquid surface (d0/2 outside the surface
  // particles) to the particle-centre surface. The pressure acts on the liquid surface, but a surface
  // layer of particles keeps its thickness as it moves: on a sphere of radius R the centres sit at
  // R_c = R - d0/2, so the work a pressure variation does per unit displacement of the particles,
  // and with it the restoring force of a capillary wave, is short by about (R_c/R)^2 = 1/J.
  // Measured, mode-2 water drop, 25 ms: period +8.6 / +9.6 / +6.9 % at R = 7 / 8 / 10 d0 without J,
  // +1.7 / +4.4 / +2.6 % with it, and the decay per period from 25 / 13 / 13 % to 4 / 3 / 2 %
  // (Lamb: 4 %). Measured on the same drop (R = 8 d0): the force delivered is 98 % of the continuum
  // traction of the P_L the particles carry, and P_L reads 90 % of the mode's curvature. The same J
  // raises the Rayleigh-Plateau growth rate by about sqrt(J). J -> 1 as d0 kappa -> 0: it changes
  // only the first-order error.
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const std::size_t n = f.size();
  psi_.resize(n);
  J_band_.resize(n);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    double sumW = 0, sumWP = 0, sumWJ = 0;
    if (PL_[i] != 0.0) {
      sumW = s.kernel.W(0.0);
      sumWP = sumW * PL_[i];
      sumWJ = sumW * J_surface_[i];
    }
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (PL_[j] == 0.0) continue;
      const double W = P.W(k);
      sumW += W;
      sumWP += W * PL_[j];
      sumWJ += W * J_surface_[j];
    }
    psi_[i] = sumW > 0 ? sumWP / sumW : 0.0;
    J_band_[i] = sumW > 0 ? sumWJ / sumW : 1.0;
  }
  const double V = s.m / s.rho0;
  auto& a = s.fluid.a;
  // The gradient is kernel-corrected (kernel_correction.hpp): at a surface particle the plain
  // difference form reads only about half of the tangential gradient of P_L, the very gradient that
  // drives capillary waves (measured, mode-2 drop R = 8 d0: period +21 % without, +10 % with it).
  // The correction matrix is built only where the gradient is not zero (the surface band and its
  // edge).
  a_capillary_.resize(n);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 g = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (psi_[j] != psi_[i]) g += ((psi_[j] - psi_[i]) * P.g(k)) * P.x(k);
    }
    if (g == Vec3::Zero()) {  // away from the surface band: no force, no correction to build
      a_capillary_[i] = Vec3::Zero();
      continue;
    }
    // On surface particles only the tangential part is corrected: the normal part of grad psi
    // there is the band's own step, and doubling it doubles the normal kicks of the P_L noise
    // (measured, static drop: +1.3 % volume in 20 ms with the full correction).
    Vec3 correction = kernel_correction(s, P, i) * g - g;
    const Vec3& ni = n_smooth_[i];
    if (ni.squaredNorm() > 0) correction -= ni * ni.dot(correction);
    a_capillary_[i] = -J_band_[i] * (V / s.rho0) * (g + correction);
  }
  // The force is internal to each body of liquid: its sum over a body is removed
  // (liquid_bodies.hpp), across the inflow only for a body held by a nozzle.
  bodies_.find(s, nb);
  bodies_.remove_mean(s, a_capillary_);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) a[i] += a_capillary_[i];
}

void SurfaceTension::finish_velocity(State& s, const Neighbours& nb) {
  // The filter is internal too: it must not change a free body's momentum, nor a held body's
  // across the inflow (liquid_bodies.hpp). The bodies are those of accelerate(), this step's.
  auto& dv = a_capillary_;  // free after accelerate(): its storage holds the filter's change
  surface_velocity_change(s, nb, velocity_filter_, dv);
  bodies_.remove_mean(s, dv);
  auto& v = s.fluid.v;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < v.size(); ++i) v[i] += dv[i];
}

void SurfaceTension::compact_frame_fields(const std::vector<std::uint8_t>& keep) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < PL_.size() && i < keep.size(); ++i)
    if (keep[i]) PL_[out++] = PL_[i];
  PL_.resize(out);
}

std::vector<KeySpec> SurfaceTension::schema() {
  return {{"effects.surface_tension.capillary_factor", Type::Real, Value{0.5}, in_range(0.0, 1.0, true),
           "C in dt <= C sqrt(rho0 d0^3 / (2 pi gamma))"},
          {"effects.surface_tension.plane_pairs", Type::Integer, Value{std::int64_t{2}}, in_range(1, kMaxPlanePairs),
           "pairs of orthogonal curvature planes per surface particle (1: the paper's two planes, along the principal "
           "directions)"},
          {"effects.surface_tension.curvature_normals", Type::String, Value{std::string("liquid_and_walls")},
           one_of({"liquid_and_walls", "liquid"}),
           "the normals the curvature is taken from next to a wall: liquid_and_walls (the surface detection's, walls "
           "counted as liquid) or liquid (the weighted centre of the liquid neighbours alone: a wall is not liquid)"},
          {"effects.surface_tension.velocity_filter", Type::Real, Value{0.3}, in_range(0.0, 1.0),
           "eps2 of the surface band's velocity filter towards its quadratic fit (0: off)"},
          {"effects.surface_tension.velocity_filter_linear", Type::Real, Value{0.06}, in_range(0.0, 1.0),
           "eps1 of the surface band's velocity filter towards its linear fit (0: off); eps1 + eps2 <= 1"}};
}

std::unique_ptr<Effect> SurfaceTension::make(const Scene& scene, const State&) {
  const double eps2 = scene.real("effects.surface_tension.velocity_filter");
  const double eps1 = scene.real("effects.surface_tension.velocity_filter_linear");
  if (eps1 + eps2 > 1)
    scene.fail("effects.surface_tension.velocity_filter_linear",
               "velocity_filter + velocity_filter_linear must be at most 1 (each is a fraction of the way to a fit)");
  if (!(scene.real("fluid.surface_tension") > 0))
    scene.fail("fluid.surface_tension", "must be > 0 when [effects.surface_tension] is on (gamma [N/m], water: 0.0728)");
  return std::make_unique<SurfaceTension>(scene.real("fluid.surface_tension"),
                                          scene.real("effects.surface_tension.capillary_factor"),
                                          static_cast<int>(scene.integer("effects.surface_tension.plane_pairs")),
                                          VelocityFilter{eps2, eps1},
                                          scene.string("effects.surface_tension.curvature_normals") == "liquid");
}

TimeStepLimit SurfaceTension::time_step_limit(const State& s) const {
  return {capillary_factor_ * std::sqrt(s.rho0 * s.d0 * s.d0 * s.d0 / (2 * std::numbers::pi * gamma_)), "capillary"};
}

}  // namespace jetsph
