// M4 cubic-spline kernel (Monaghan & Lattanzio 1985), the kernel of the paper (§2.2).
//   q = r/h,  sigma = 1/(pi h^3)  (3D),  support 2h
//   W(q) = sigma (1 - 3/2 q^2 + 3/4 q^3)   0 <= q < 1
//        = sigma 1/4 (2 - q)^3            1 <= q < 2
//        = 0                              q >= 2
//   grad_i W_ij = dW/dr (r_ij) x_ij / r_ij,   x_ij = x_i - x_j
#pragma once
#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace jetsph {

using Vec3 = Eigen::Vector3d;

struct CubicSpline {
  double h;
  double sigma;
  double support;  // 2h
  // Squared distances beyond which W, dW/dr and grad W are exactly 0 (q >= 2 even after the
  // rounding of sqrt and r/h): pair loops skip such pairs, the skin of the Verlet lists, without
  // a square root or a division, and their sums keep the same bits.
  double outside2;
  double inv_h;

  CubicSpline() : CubicSpline(1.0) {}
  explicit CubicSpline(double h_)
      : h(h_), sigma(1.0 / (std::numbers::pi * h_ * h_ * h_)), support(2.0 * h_),
        outside2(4.0 * h_ * h_ * (1.0 + 1e-9)), inv_h(1.0 / h_) {}

  bool outside(double r2) const { return r2 > outside2; }

  double W(double r) const {
    const double q = r / h;
    if (q < 1.0) return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    if (q < 2.0) {
      const double t = 2.0 - q;
      return sigma * 0.25 * t * t * t;
    }
    return 0.0;
  }

  // dW/dr (negative inside the support).
  double dWdr(double r) const {
    const double q = r / h;
    if (q < 1.0) return sigma / h * (-3.0 * q + 2.25 * q * q);
    if (q < 2.0) {
      const double t = 2.0 - q;
      return -sigma / h * 0.75 * t * t;
    }
    return 0.0;
  }

  // W(r) and (dW/dr)/r in one evaluation (grad_i W_ij = (dW/dr)/r x_ij; 0 at r = 0 by symmetry).
  void values(double r, double& w, double& g) const {
    const double q = r * inv_h;
    if (q < 1.0) {
      w = sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
      g = r > 0.0 ? sigma * inv_h * (-3.0 * q + 2.25 * q * q) / r : 0.0;
    } else if (q < 2.0) {
      const double t = 2.0 - q;
      w = sigma * 0.25 * t * t * t;
      g = -sigma * inv_h * 0.75 * t * t / r;
    } else {
      w = g = 0.0;
    }
  }

  // grad_i W(x_i - x_j); zero at r = 0 by symmetry.
  Vec3 gradW(const Vec3& xij, double r) const {
    if (r <= 0.0) return Vec3::Zero();
    return (dWdr(r) / r) * xij;
  }
};

}  // namespace jetsph
