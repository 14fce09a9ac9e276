#include "solver/kinds/jet/ring_layout.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace jetsph {

namespace {
// n points on the circle of radius r, the first at the angle offset * (2 pi / n).
void add_ring(double r, long n, double offset, std::vector<Eigen::Vector2d>& out) {
  for (long j = 0; j < n; ++j) {
    const double theta = 2 * std::numbers::pi * (static_cast<double>(j) + offset) / static_cast<double>(n);
    out.emplace_back(r * std::cos(theta), r * std::sin(theta));
  }
}
// The even count nearest to x, at least 4: a ring of an even count is symmetric under a half turn.
long even_count(double x) { return std::max(4L, 2 * std::lround(0.5 * x)); }
}  // namespace

RingLayout disc_rings(double R, double d0) {
  const long K = std::max(1L, std::lround(R / d0));
  const double a = R / static_cast<double>(K);
  RingLayout out;
  for (long k = 0; k < K; ++k) {
    const double middle = (static_cast<double>(k) + 0.5) * a;
    const long n = even_count(2 * std::numbers::pi * middle / a);
    // The innermost ring's 4 points at a/2 would be 0.71 a apart: placed where their spacing equals
    // their gap to the next ring, 2 r sin(pi/4) = 1.5 a - r, both 0.88 a.
    const double r = k == 0 && K > 1 ? 1.5 * a / (1 + 2 * std::sin(std::numbers::pi / static_cast<double>(n))) : middle;
    add_ring(r, n, k % 2 ? 0.5 : 0.0, out.points);
    out.areas.insert(out.areas.end(), static_cast<std::size_t>(n),
                     2 * std::numbers::pi * middle * a / static_cast<double>(n));  // its share of the annulus
    out.bands.insert(out.bands.end(), static_cast<std::size_t>(n),
                     Eigen::Vector2d(static_cast<double>(k) * a, static_cast<double>(k + 1) * a));
  }
  return out;
}

std::vector<Eigen::Vector2d> annulus_rings(double R, double d0, long layers) {
  std::vector<Eigen::Vector2d> out;
  for (long l = 0; l < layers; ++l) {
    const double r = R + (static_cast<double>(l) + 0.5) * d0;
    add_ring(r, even_count(2 * std::numbers::pi * r / d0), l % 2 ? 0.5 : 0.0, out);
  }
  return out;
}

}  // namespace jetsph
