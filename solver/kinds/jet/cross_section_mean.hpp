// The inflow profile's mean over the cross-section a column of the nozzle stands for, so that the
// column, moving at that mean, carries its cross-section's flux (a finite-volume view of the
// inflow): for f = 2 (1 - r^2/R^2) the flux through the area A is A times the mean of f over A,
// not A f(r_c). The two differ where the profile is curved over the area: in the interior by
// 2 d0^2 / (6 R^2) (a cell's second moment), at the wall by much more. A lattice column whose
// centre lies 0.05 d0 inside the wall (R = 5 d0: the columns at (3.5, 3.5) d0) would leave the
// nozzle at f = 0.04 at its centre, where the liquid of its cell (55 % of the cell inside the
// nozzle) moves at f = 0.20 on average.
//   cell_mean:    over the part of the square cell [x_c +- d0/2] x [y_c +- d0/2] inside r < R
//                 (midpoint rule on kCellPoints^2 points: for the Poiseuille f within
//                 (d0/R)^2 / (3 kCellPoints^2), 3e-6 at R = 5 d0)
//   annulus_mean: over the annulus r_in <= r < r_out, sum f(r) r dr / sum r dr (midpoint rule)
#pragma once
#include <Eigen/Core>
#include <functional>

namespace jetsph {

constexpr int kCellPoints = 64;

double cell_mean(const std::function<double(double)>& f, const Eigen::Vector2d& centre, double d0, double R);
double annulus_mean(const std::function<double(double)>& f, double r_in, double r_out);

}  // namespace jetsph
