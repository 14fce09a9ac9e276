#include "solver/incompressibility/surface_velocity.hpp"

#include <algorithm>

#include "solver/core/kernel_correction.hpp"

namespace jetsph {

// The part of v that moves surface particle i into the walls in its support: the component along
// n = sum_w W_iw x_iw / |...| (from the walls towards i) of v - v_wall, when it is negative.
Vec3 SurfaceVelocity::approach(const State& s, const SupportPairs& P, std::size_t i, const Vec3& v) {
  double sw = 0;
  Vec3 n = Vec3::Zero(), vw = Vec3::Zero();
  for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
    sw += P.wall_W(k);
    n += P.wall_W(k) * P.wall_x(k);
    vw += P.wall_W(k) * s.walls.v[P.w(k)];
  }
  if (sw <= 0 || n.squaredNorm() == 0) return Vec3::Zero();
  n.normalize();
  const double vn = (v - vw / sw).dot(n);
  return vn < 0 ? Vec3(vn * n) : Vec3::Zero();
}

void SurfaceVelocity::apply(State& s, const Neighbours& nb) {
  const SupportPairs& P = nb.support();
  band_gradients(s, P);
  if (form_ == SurfaceVelocityForm::exchange) exchange(s, P);
  else extend(s, P);
  auto& f = s.fluid;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.surface[i] && !f.driven[i]) f.v[i] -= approach(s, P, i, f.v[i]);
}

// (grad v)_i of the non-surface particles next to the surface, from their non-surface neighbours and
// walls only, with the kernel correction of those pairs: sum_j V (v_j - v_i) (L_i grad_i W_ij)^T.
void SurfaceVelocity::band_gradients(const State& s, const SupportPairs& P) {
  const auto& f = s.fluid;
  const std::size_t n = f.size();
  const double V = s.m / s.rho0;
  slot_.assign(n, kNone);
  std::uint32_t band = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!f.surface[i] && f.near_surface[i]) slot_[i] = band++;
  gradv_.resize(band);
  valid_.resize(band);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t b = slot_[i];
    if (b == kNone) continue;
    KernelMoment M;
    Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      if (f.surface[P.j(k)]) continue;
      M.add((V * P.g(k)) * P.x(k), P.x(k));
      Q += (V * P.g(k)) * (f.v[P.j(k)] - f.v[i]) * P.x(k).transpose();
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      M.add((V * P.wall_g(k)) * P.wall_x(k), P.wall_x(k));
      Q += (V * P.wall_g(k)) * (s.walls.v[P.w(k)] - f.v[i]) * P.wall_x(k).transpose();
    }
    const Eigen::Matrix3d L = M.correction();
    valid_[b] = L != Eigen::Matrix3d::Identity();  // a moment too degenerate to correct: not used
    gradv_[b] = Q * L.transpose();
  }
}

// In place: a surface particle's value is read from non-surface neighbours only.
void SurfaceVelocity::extend(State& s, const SupportPairs& P) {
  auto& f = s.fluid;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f.surface[i] || f.driven[i]) continue;
    double sw = 0, sw0 = 0;
    Vec3 sum = Vec3::Zero(), sum0 = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (f.surface[j]) continue;
      sw0 += P.W(k);
      sum0 += P.W(k) * f.v[j];
      const std::uint32_t b = slot_[j];
      if (b == kNone || !valid_[b]) continue;  // driven liquid too: its velocity is the inflow's
      sw += P.W(k);
      sum += P.W(k) * (f.v[j] + gradv_[b] * P.x(k));  // x_sj = x_s - x_j
    }
    if (sw > 0) f.v[i] = sum / sw;
    else if (sw0 > 0) f.v[i] = sum0 / sw0;  // none with a gradient: their mean
  }
}

// Each particle sums its own side of its pairs (s: + d_sj over its payers j; j: - d_sj over its
// surface neighbours s), so every pair's two changes are the same number and the sums need no atomics.
void SurfaceVelocity::exchange(State& s, const SupportPairs& P) {
  auto& f = s.fluid;
  const std::size_t n = f.size();
  auto free_surface = [&](std::uint32_t i) { return f.surface[i] && !f.driven[i]; };
  weight_.assign(n, 0.0);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    const auto self = static_cast<std::uint32_t>(i);
    const bool surface = free_surface(self);
    if (!surface && !pays(f, self)) continue;
    double w = 0;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k)
      if (surface ? pays(f, P.j(k)) : free_surface(P.j(k))) w += P.W(k);
    weight_[i] = w;
  }
  before_ = f.v;
  const std::vector<Vec3>& v = before_;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    const auto self = static_cast<std::uint32_t>(i);
    const bool surface = free_surface(self);
    if (!surface && !pays(f, self)) continue;
    Vec3 dv = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (surface && pays(f, j)) {  // i = s, j beneath it; P.x(k) = x_s - x_j
        const double a = kExchange * P.W(k) / std::max(weight_[i], weight_[j]);
        dv += a * (v[j] + gradv_[slot_[j]] * P.x(k) - v[i]);
      } else if (!surface && free_surface(j)) {  // i beneath, j = s; P.x(k) = x_i - x_s
        const double a = kExchange * P.W(k) / std::max(weight_[i], weight_[j]);
        dv -= a * (v[i] - gradv_[slot_[i]] * P.x(k) - v[j]);
      }
    }
    f.v[i] += dv;
  }
  smooth_threads(s, P);
}

// A surface particle t with no liquid beneath (no non-surface neighbour and no wall: a thread, a neck
// about to pinch, a small drop) has no target; it and its free neighbours j move towards each
// other's velocity instead, d_tj = theta W_tj (v_j - v_t) / max(T_t, T_j) (XSPH's average, Monaghan
// 1989, in pairs: the momentum kept), T the particles' sums of W over such pairs. Without it the particles of a neck
// run away on their own one-sided gradients (the quick study's 0.38 m/s jet at R = 3 d0: 7.3 m/s at
// the pinch, measured).
void SurfaceVelocity::smooth_threads(State& s, const SupportPairs& P) {
  auto& f = s.fluid;
  const std::size_t n = f.size();
  is_thread_.assign(n, 0);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    if (!f.surface[i] || f.driven[i] || P.wall_end(i) > P.wall_begin(i)) continue;
    bool beneath = false;
    for (std::uint32_t k = P.begin(i); k < P.end(i) && !beneath; ++k) beneath = !f.surface[P.j(k)];
    is_thread_[i] = !beneath;
  }
  auto pair = [&](std::uint32_t i, std::uint32_t j) { return !f.driven[j] && (is_thread_[i] || is_thread_[j]); };
  thread_weight_.assign(n, 0.0);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    if (f.driven[i]) continue;
    double w = 0;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k)
      if (pair(static_cast<std::uint32_t>(i), P.j(k))) w += P.W(k);
    thread_weight_[i] = w;
  }
  before_ = f.v;
  const std::vector<Vec3>& v = before_;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    if (thread_weight_[i] == 0) continue;
    Vec3 dv = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (pair(static_cast<std::uint32_t>(i), j))
        dv += (kExchange * P.W(k) / std::max(thread_weight_[i], thread_weight_[j])) * (v[j] - v[i]);
    }
    f.v[i] += dv;
  }
}

}  // namespace jetsph
