// An axisymmetric cross-section for the nozzle (jet.inflow_layout = "rings"): the disc r < R in
// K = max(1, round(R / d0)) rings of width a = R / K, ring k (from the axis) at r_k = (k + 1/2) a with
// n_k points, the even count nearest to 2 pi r_k / a and at least 4, every other ring turned by half
// a spacing (the innermost 4 at 0.62 a, where their spacing equals their gap to the next ring); each
// point stands for its share of its annulus, A_k = 2 pi (k + 1/2) a^2 / n_k, so the areas add up to
// pi R^2 exactly. A ring of n points has no azimuthal moment sum_j exp(i m theta_j) below
// m = n, so the layout forces no mode below m = 4 anywhere and m = 4 only at its innermost ring, where
// the square lattice clipped to the circle forces m = 4 at every radius (DualSPHysics lays circular
// inlets out in rings too). Even counts keep the lattice's mirror symmetries (x -> -x, y -> -y), so
// that a sideways force cannot arise from the layout: with odd counts (3, 9, 16, 22 at R = 3.75 d0) the
// coarse jet's axis wandered 0.12-0.24 mm, 20-100 times the lattice's. The wall around it: rings at
// R + (l + 1/2) d0, l = 0 .. layers - 1, the even count nearest to 2 pi r / d0 points each.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace jetsph {

struct RingLayout {
  std::vector<Eigen::Vector2d> points;  // (x, y) of each column
  std::vector<double> areas;            // the cross-section each column stands for [m^2]
  std::vector<Eigen::Vector2d> bands;   // the annulus (r_in, r_out) that cross-section lies in [m]
};

RingLayout disc_rings(double R, double d0);
std::vector<Eigen::Vector2d> annulus_rings(double R, double d0, long layers);

}  // namespace jetsph
