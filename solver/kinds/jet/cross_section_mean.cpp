#include "solver/kinds/jet/cross_section_mean.hpp"

#include <cmath>

namespace jetsph {

double cell_mean(const std::function<double(double)>& f, const Eigen::Vector2d& centre, double d0, double R) {
  double sum = 0;
  long inside = 0;
  for (int a = 0; a < kCellPoints; ++a)
    for (int b = 0; b < kCellPoints; ++b) {
      const double x = centre.x() + ((a + 0.5) / kCellPoints - 0.5) * d0;
      const double y = centre.y() + ((b + 0.5) / kCellPoints - 0.5) * d0;
      const double r = std::hypot(x, y);
      if (r >= R) continue;
      sum += f(r);
      ++inside;
    }
  return inside > 0 ? sum / static_cast<double>(inside) : f(centre.norm());
}

double annulus_mean(const std::function<double(double)>& f, double r_in, double r_out) {
  constexpr int kPoints = 256;
  double sum = 0, weight = 0;
  for (int k = 0; k < kPoints; ++k) {
    const double r = r_in + (k + 0.5) / kPoints * (r_out - r_in);
    sum += f(r) * r;
    weight += r;
  }
  return sum / weight;
}

}  // namespace jetsph
