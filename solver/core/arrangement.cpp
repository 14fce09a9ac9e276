#include "solver/core/arrangement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "solver/core/neighbours.hpp"
#include "solver/core/splitmix.hpp"
#include "solver/core/support_pairs.hpp"

namespace jetsph {

namespace {

constexpr double kBeta = 0.1;        // of h^2
constexpr double kStiffness = 8;     // the pseudo-pressure's response to the relative density
constexpr double kCap = 0.05;        // of d0 per iteration
constexpr double kConverged = 1e-4;  // of d0: the largest motion of an iteration at which it stops
constexpr int kMaxIterations = 3000;
constexpr double kClumping = 0.2;    // of (W_ij / W(d0))^4: the repulsion of close pairs (Monaghan 2000)

// G(d) = 2 pi int_d^2h W(r) r dr on a table of d, linear in between.
class MissingSupport {
 public:
  explicit MissingSupport(const CubicSpline& W) : step_(W.support / kRows) {
    table_.assign(kRows + 1, 0.0);
    const int sub = 64;
    for (int k = kRows - 1; k >= 0; --k) {  // from the support inwards, Simpson on each row
      const double a = k * step_, b = a + step_;
      double part = 0;
      for (int m = 0; m <= sub; ++m) {
        const double r = a + (b - a) * m / sub, w = (m == 0 || m == sub) ? 1 : (m % 2 ? 4 : 2);
        part += w * W.W(r) * r;
      }
      table_[k] = table_[k + 1] + 2 * std::numbers::pi * part * (b - a) / (3 * sub);
    }
    volume_.assign(kRows + 1, 0.0);
    for (int k = kRows - 1; k >= 0; --k) volume_[k] = volume_[k + 1] + 0.5 * (table_[k] + table_[k + 1]) * step_;
  }
  double operator()(double d) const { return at(table_, d); }
  // M(d) = int_d^2h G(s) ds: the kernel sum's own missing part beyond the plane.
  double volume(double d) const { return at(volume_, d); }

 private:
  double at(const std::vector<double>& t, double d) const {
    if (d <= 0) return t[0];
    const double u = d / step_;
    const auto k = static_cast<std::size_t>(u);
    if (k >= kRows) return 0.0;
    return t[k] + (u - k) * (t[k + 1] - t[k]);
  }
  static constexpr int kRows = 256;
  double step_;
  std::vector<double> table_, volume_;
};

Vec3 unit_gradient(const std::function<double(const Vec3&)>& phi, const Vec3& x, double e) {
  Vec3 g;
  for (int c = 0; c < 3; ++c) {
    Vec3 a = x, b = x;
    a[c] += e, b[c] -= e;
    g[c] = phi(a) - phi(b);
  }
  return g.squaredNorm() > 0 ? Vec3(g.normalized()) : Vec3::Zero();
}

void jitter(State& s, double amplitude, std::uint64_t seed) {
  SplitMix random(seed);
  auto& f = s.fluid;
  for (std::size_t i = 0; i < f.size(); ++i) {
    Vec3 d;
    do d = Vec3(random.uniform(), random.uniform(), random.uniform());
    while (d.squaredNorm() > 1.0);
    if (f.driven[i]) continue;  // drawn for every particle: the stream does not depend on the kind
    f.x[i] += (amplitude * s.d0) * d;
    s.box.wrap(f.x[i]);
  }
}

// Puts particles beyond phi = -d0/2 back onto it (Newton steps along the gradient).
void bound(State& s, const std::function<double(const Vec3&)>& phi) {
  auto& f = s.fluid;
  const double limit = -0.5 * s.d0, e = 1e-3 * s.d0;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.driven[i]) continue;
    for (int it = 0; it < 4; ++it) {
      const double p = phi(f.x[i]);
      if (p <= limit) break;
      f.x[i] -= (p - limit + 1e-6 * s.d0) * unit_gradient(phi, f.x[i], e);
    }
    s.box.wrap(f.x[i]);
  }
}

// Every particle's depth -phi in the body and, within the support of its surface, the body's normal.
void measure_body(const State& s, const std::function<double(const Vec3&)>& phi, std::vector<double>& depth,
                  std::vector<Vec3>& normal) {
  const auto& f = s.fluid;
  const double e = 1e-3 * s.d0;
  depth.resize(f.size());
  normal.resize(f.size());
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < f.size(); ++i) {
    depth[i] = -phi(f.x[i]);
    normal[i] = depth[i] < s.kernel.support ? unit_gradient(phi, f.x[i], e) : Vec3::Zero();
  }
}

// The kernel sum of every particle relative to the lattice's, the part beyond the body added.
void relative_density(const State& s, const Neighbours& nb, const std::vector<double>& depth, const MissingSupport& G,
                      std::vector<double>& c) {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0, W0 = s.kernel.W(0.0);
  c.assign(f.size(), 0.0);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    double sum = W0;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) sum += P.W(k);
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) sum += P.wall_W(k);
    c[i] = V * sum + G.volume(depth[i]) - 1.0;
  }
}

// One packing iteration: every free particle's shift.
void packing_shift(const State& s, const Neighbours& nb, const std::vector<double>& depth,
                   const std::vector<Vec3>& normal, const MissingSupport& G, const std::vector<double>& c,
                   std::vector<Vec3>& dx) {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0, W_d0 = s.kernel.W(s.d0);
  const double scale = -kBeta * s.kernel.h * s.kernel.h, cap = kCap * s.d0;
  dx.assign(f.size(), Vec3::Zero());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.driven[i]) continue;
    Vec3 sum = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const double q = P.W(k) / W_d0, q2 = q * q;
      sum += (V * (1 + kStiffness * (c[i] + c[P.j(k)]) + kClumping * q2 * q2) * P.g(k)) * P.x(k);
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) sum += (V * (1 + 2 * kStiffness * c[i]) * P.wall_g(k)) * P.wall_x(k);
    if (depth[i] < s.kernel.support) sum += ((1 + 2 * kStiffness * c[i]) * G(depth[i])) * normal[i];
    const Vec3 d = scale * sum;
    const double len = d.norm();
    dx[i] = len > cap ? Vec3(d * (cap / len)) : d;
  }
}

}  // namespace

ArrangementRelaxation relax_arrangement(State& s, const std::function<double(const Vec3&)>& phi, double amplitude,
                                        std::uint64_t seed) {
  ArrangementRelaxation r;
  auto& f = s.fluid;
  const MissingSupport G(s.kernel);
  Neighbours nb(s, kSkinRatio * s.d0);
  if (amplitude > 0) jitter(s, amplitude, seed);
  bound(s, phi);
  nb.build(s);
  std::vector<Vec3> dx, before, normal;
  std::vector<double> c, depth;
  for (r.iterations = 1; r.iterations <= kMaxIterations; ++r.iterations) {
    nb.refresh(s);
    measure_body(s, phi, depth, normal);
    relative_density(s, nb, depth, G, c);
    packing_shift(s, nb, depth, normal, G, c, dx);
    before = f.x;
    for (std::size_t i = 0; i < f.size(); ++i) f.x[i] += dx[i];
    bound(s, phi);
    double moved = 0;  // through a periodic side a particle's step is the box length less
    for (std::size_t i = 0; i < f.size(); ++i) moved = std::max(moved, s.box.minimum_image(f.x[i] - before[i]).norm());
    r.last_motion_max = moved / s.d0;
    if (r.last_motion_max < kConverged) break;
  }
  r.iterations = std::min(r.iterations, kMaxIterations);
  nb.refresh(s);
  measure_body(s, phi, depth, normal);
  relative_density(s, nb, depth, G, c);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.driven[i]) continue;
    lo = std::min(lo, c[i]), hi = std::max(hi, c[i]), sum += c[i], ++count;
  }
  if (count) r.density_spread = hi - lo, r.density_mean = 1 + sum / static_cast<double>(count);
  return r;
}

}  // namespace jetsph
