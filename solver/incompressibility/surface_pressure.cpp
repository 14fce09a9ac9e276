#include "solver/incompressibility/surface_pressure.hpp"

#include "solver/core/support_pairs.hpp"

#include <algorithm>

namespace jetsph {

namespace {
// The surface particles that carry a value (free, flagged) and, for each, its support pairs with
// such particles, in the pairs' order: every pass of the filter reads these instead of all pairs.
void surface_graph(const State& s, const SupportPairs& P, SurfaceGraph& g) {
  const auto& f = s.fluid;
  auto carries = [&](std::size_t i) { return f.surface[i] && !f.driven[i]; };
  g.rows.clear();
  for (std::size_t i = 0; i < f.size(); ++i)
    if (carries(i)) g.rows.push_back(static_cast<std::uint32_t>(i));
  const std::size_t m = g.rows.size();
  g.offset.assign(m + 1, 0);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t r = 0; r < m; ++r) {
    std::uint32_t count = 0;
    for (std::uint32_t k = P.begin(g.rows[r]); k < P.end(g.rows[r]); ++k) count += carries(P.j(k));
    g.offset[r + 1] = count;
  }
  for (std::size_t r = 0; r < m; ++r) g.offset[r + 1] += g.offset[r];
  g.j.resize(g.offset[m]);
  g.W.resize(g.offset[m]);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t r = 0; r < m; ++r) {
    std::uint32_t q = g.offset[r];
    for (std::uint32_t k = P.begin(g.rows[r]); k < P.end(g.rows[r]); ++k)
      if (carries(P.j(k))) g.j[q] = P.j(k), g.W[q++] = static_cast<float>(P.W(k));
  }
}

// p <- A p over the surface particles (the kernel-weighted mean of i and its surface neighbours that
// carry a value; 0: none). p and scratch are 0 off the surface rows, and stay so.
void average_over_surface(const SurfaceGraph& g, double W0, std::vector<double>& p, std::vector<double>& scratch) {
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t r = 0; r < g.rows.size(); ++r) {
    const std::uint32_t i = g.rows[r];
    double sw = 0, sp = 0;
    if (p[i] != 0.0) sw = W0, sp = W0 * p[i];
    for (std::uint32_t q = g.offset[r]; q < g.offset[r + 1]; ++q)
      if (const double pj = p[g.j[q]]; pj != 0.0) sw += g.W[q], sp += g.W[q] * pj;
    scratch[i] = sw > 0 ? sp / sw : 0.0;
  }
  p.swap(scratch);
}

// p <- 2 smooth - p (smooth = A^m of the given values raw, p = A^2m of them), bounded by the range of
// raw over i and its surface neighbours: the correction restores what the averages took from a
// resolved mode, and no filter of the values may leave the range of the data it filters. Only surface
// rows carry a smooth value; the others keep p (0).
void twice_within_range(const SurfaceGraph& g, const std::vector<double>& raw, const std::vector<double>& smooth,
                        std::vector<double>& p) {
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t r = 0; r < g.rows.size(); ++r) {
    const std::uint32_t i = g.rows[r];
    if (smooth[i] == 0.0) continue;
    double lo = smooth[i], hi = smooth[i];
    if (raw[i] != 0.0) lo = std::min(lo, raw[i]), hi = std::max(hi, raw[i]);
    for (std::uint32_t q = g.offset[r]; q < g.offset[r + 1]; ++q)
      if (const double rj = raw[g.j[q]]; rj != 0.0) lo = std::min(lo, rj), hi = std::max(hi, rj);
    p[i] = std::clamp(2 * smooth[i] - p[i], lo, hi);  // row i reads only its own p
  }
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
  if (passes > 0) {
    surface_graph(s, P, work.graph);
    work.scratch.assign(n, 0.0);
  }
  const double W0 = s.kernel.W(0.0);
  if (twice) work.raw = p;
  for (int pass = 0; pass < passes; ++pass) average_over_surface(work.graph, W0, p, work.scratch);
  if (twice) {
    work.smooth = p;  // A^m p
    for (int pass = 0; pass < passes; ++pass) average_over_surface(work.graph, W0, p, work.scratch);
    twice_within_range(work.graph, work.raw, work.smooth, p);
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
