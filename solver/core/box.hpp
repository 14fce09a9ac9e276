// The simulation box: which axes are periodic and over what length.
// Periodic images follow the minimum-image convention, valid while the period exceeds twice the
// neighbour radius (checked when the neighbour search is built).
#pragma once
#include <Eigen/Core>
#include <array>
#include <cmath>

namespace jetsph {

struct Box {
  std::array<bool, 3> periodic{false, false, false};
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();      // lower corner of each periodic axis
  Eigen::Vector3d length = Eigen::Vector3d::Zero();  // period along each periodic axis

  bool any_periodic() const { return periodic[0] || periodic[1] || periodic[2]; }

  // Bring a position back into [lo, lo + length) along periodic axes.
  void wrap(Eigen::Vector3d& x) const {
    for (int k = 0; k < 3; ++k)
      if (periodic[k]) x[k] -= length[k] * std::floor((x[k] - lo[k]) / length[k]);
  }

  // Shortest periodic image of a separation vector.
  Eigen::Vector3d minimum_image(Eigen::Vector3d d) const {
    for (int k = 0; k < 3; ++k)
      if (periodic[k]) d[k] -= length[k] * std::nearbyint(d[k] / length[k]);
    return d;
  }
};

}  // namespace jetsph
