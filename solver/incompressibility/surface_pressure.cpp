#include "solver/incompressibility/surface_pressure.hpp"

#include "solver/core/support_pairs.hpp"

namespace jetsph {

void surface_boundary_pressure(const State& s, const Neighbours& nb, const std::vector<std::uint8_t>& rows,
                               const std::vector<double>* surface_pressure, int passes, std::vector<double>& p,
                               std::vector<double>& scratch) {
  const auto& f = s.fluid;
  const std::size_t n = f.size();
  const SupportPairs& P = nb.support();
  p.assign(n, 0.0);
  if (!surface_pressure) return;
  for (std::size_t i = 0; i < n; ++i)
    if (f.surface[i] && !f.driven[i]) p[i] = (*surface_pressure)[i];
  const double W0 = s.kernel.W(0.0);
  for (int pass = 0; pass < passes; ++pass) {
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
