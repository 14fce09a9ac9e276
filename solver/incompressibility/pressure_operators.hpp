// The discrete operators of the pressure projection (pressure_projection.hpp), in psi = dt p / rho0
// (a velocity potential: v = v* - G psi):
//   G_i psi = L_i [sum_j V (psi_j - psi_i) grad_i W_ij + sum_w V (psi_w - psi_i) grad_i W_iw]
//   D_i u   = sum_j V (u_j - u_i) . L_i grad_i W_ij + sum_w V N_w (u_w - u_i) . L_i grad_i W_iw
// V = m / rho0, L_i the kernel-gradient correction (Bonet & Lok 1999) over fluid and wall neighbours:
// both are exact for linear fields, so a hydrostatic pressure balances gravity exactly on any particle
// arrangement and a uniform pressure (a static drop's Laplace pressure) gives no force at all.
// N_w, the wall's normal projector (state.hpp): a wall is impermeable along its normal and holds only
// that component of the relative velocity. Why: with the full u_w - u_i, liquid sliding past the end of
// a wall reads as a source (measured: a plug jet without forces, whose exact solution is u = U and
// p = 0, left the nozzle 6 % slow, the lip at -7 Pa). D G is the exact projection (after the solve,
// D v = 0 to the tolerance). Its stencil has modes that G cannot see (pressure oscillating from
// particle to particle), which the solve would otherwise pump without bound; the stabiliser of
// Rhie & Chow (1983) removes them:
//   S_i psi = sum_j w_ij [(psi_j - psi_i) - (G_i psi + G_j psi)/2 . (x_j - x_i)],
//   w_ij = -2 V (dW/dr)/r r^2 / (r^2 + eta^2)   (the compact Laplacian's weights, Morris et al. 1997),
// which is zero for every quadratic field (the trapezoidal rule is exact there) and is the compact
// Laplacian for the particle-scale modes. The rows solve D(v* - G psi) - alpha S psi = 0.
// Boundaries: walls and driven particles (a nozzle's liquid) carry psi extrapolated from the free
// fluid (Adami, Hu & Adams 2012, with the particles' own acceleration):
//   psi_w = sum_f W_wf [psi_f + dt a_f . (x_w - x_f)] / sum_f W_wf,
// a Neumann condition that is exact for a hydrostatic field; driven particles take the same from
// their free neighbours (their motion is prescribed: they are a moving wall to the others).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

// The arrays a product works in: psi extended to the boundaries, psi_w, G psi and u. The projection
// owns them and uses them for its own evaluations between the solve's products.
struct PressureWork {
  std::vector<double> psi, psi_w;
  std::vector<Vec3> g, u;
};

class PressureOperators {
 public:
  // A support too lopsided for a consistent gradient (a thread one or two particles thick) carries
  // no row: det M_i of the kernel moment is >= 0.41 on every non-surface particle of a lattice, 0.05-0.08
  // in a thinning neck (measured), where the solve otherwise put +-1e5 Pa.
  static constexpr double kRowDeterminant = 0.25;
  // For the current support pairs: L_i, the rows (free, not surface, a consistent support), the
  // Jacobi diagonal.
  void prepare(const State& s, const Neighbours& nb, double dt, double alpha);
  bool row(std::size_t i) const { return row_[i] != 0; }
  const std::vector<std::uint8_t>& rows() const { return row_; }
  const std::vector<double>& diagonal() const { return diag_; }
  const std::vector<Eigen::Matrix3d>& correction() const { return *L_; }

  // psi of driven particles and walls from the free fluid; with constants the dt a . x terms too.
  void extrapolate(const State& s, const Neighbours& nb, std::vector<double>& psi, std::vector<double>& psi_w,
                   bool constants) const;
  void gradient(const State& s, const Neighbours& nb, const std::vector<double>& psi,
                const std::vector<double>& psi_w, std::vector<Vec3>& g) const;
  // d_i = D_i u - alpha S_i psi on the rows, 0 elsewhere; u_w = the wall velocity if with_walls, else
  // 0, a wall pair's u_w - u_i through the wall's normal projector (state.hpp); without psi (nullptr)
  // the divergence alone.
  void constraint(const State& s, const Neighbours& nb, const std::vector<Vec3>& u, bool with_walls,
                  const std::vector<double>* psi, const std::vector<Vec3>* g, const std::vector<double>* psi_w,
                  std::vector<double>& d) const;
  // y = -dt [D(-G x) - alpha S x] over the rows, x zero-extended, boundaries without constants.
  void apply(const State& s, const Neighbours& nb, const std::vector<double>& x, std::vector<double>& y,
             PressureWork& work) const;

 private:
  std::vector<std::uint8_t> row_;
  const std::vector<Eigen::Matrix3d>* L_ = nullptr;  // the neighbours' (Neighbours::corrections)
  std::vector<double> diag_;
  std::vector<double> wall_W_;  // per wall-fluid entry: W_wj of the walls' extrapolation
  double dt_ = 0, alpha_ = 1, eta2_ = 0;
};

}  // namespace jetsph
