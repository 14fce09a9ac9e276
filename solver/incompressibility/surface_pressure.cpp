#include "solver/incompressibility/surface_pressure.hpp"

#include "solver/core/support_pairs.hpp"

#include <algorithm>

namespace jetsph {

namespace {
// p <- A p over the surface particles (the kernel-weighted mean of i and its surface neighbours that
// carry a value; 0: none).
void average_over_surface(const State& s, const SupportPairs& P, std::vector<double>& p, std::vector<double>& scratch) {
  const auto& f = s.fluid;
  const std::size_t n = f.size();
  const double W0 = s.kernel.W(0.0);
  scratch.assign(n, 0.0);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    if (!f.surface[i] || f.driven[i]) continue;
    double sw = 0, sp = 0;
    if (p[i] != 0.0) sw = W0, sp = W0 * p[i];
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (f.surface[j] && !f.driven[j] && p[j] != 0.0) sw += P.W(k), sp += P.W(k) * p[j];
    }
    scratch[i] = sw > 0 ? sp / sw : 0.0;
  }
  p.swap(scratch);
}

// p <- 2 smooth - p (smooth = A^m of the given values raw, p = A^2m of them), bounded by the range of
// raw over i and its surface neighbours: the correction restores what the averages took from a
// resolved mode, and no filter of the values may leave the range of the data it filters.
void twice_within_range(const State& s, const SupportPairs& P, const std::vector<double>& raw,
                        const std::vector<double>& smooth, std::vector<double>& p, std::vector<double>& scratch) {
  const auto& f = s.fluid;
  const std::size_t n = f.size();
  scratch.resize(n);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    if (smooth[i] == 0.0) {
      scratch[i] = p[i];
      continue;
    }
    double lo = smooth[i], hi = smooth[i];
    if (raw[i] != 0.0) lo = std::min(lo, raw[i]), hi = std::max(hi, raw[i]);
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (!f.surface[j] || f.driven[j] || raw[j] == 0.0) continue;
      lo = std::min(lo, raw[j]);
      hi = std::max(hi, raw[j]);
    }
    scratch[i] = std::clamp(2 * smooth[i] - p[i], lo, hi);
  }
  p.swap(scratch);
}
}  // namespace

void surface_boundary_pressure(const State& s, const Neighbours& nb, const std::vector<std::uint8_t>& rows,
                               const std::vector<double>* surface_pressure, int passes, bool twiced,
                               std::vector<double>& p, SurfacePressureWork& work) {
  const auto& f = s.fluid;
  const std::size_t n = f.size();
  const SupportPairs& P = nb.support();
  p.assign(n, 0.0);
  if (!surface_pressure) return;
  for (std::size_t i = 0; i < n; ++i)
    if (f.surface[i] && !f.driven[i]) p[i] = (*surface_pressure)[i];
  const bool twice = twiced && passes > 0;
  if (twice) work.raw = p;
  for (int pass = 0; pass < passes; ++pass) average_over_surface(s, P, p, work.scratch);
  if (twice) {
    work.smooth = p;  // A^m p
    for (int pass = 0; pass < passes; ++pass) average_over_surface(s, P, p, work.scratch);
    twice_within_range(s, P, work.raw, work.smooth, p, work.scratch);
  }
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    if (rows[i] || f.surface[i] || f.driven[i]) continue;
    double sw = 0, sp = 0;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (f.surface[j] && !f.driven[j]) sw += P.W(k), sp += P.W(k) * p[j];
    }
    p[i] = sw > 0 ? sp / sw : 0.0;
  }
}

}  // namespace jetsph
