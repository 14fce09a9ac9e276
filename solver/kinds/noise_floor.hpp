// The noise floor of a scene at rest: how fast its particles move when the physics says they
// should not (a static drop's spurious currents, a tank's residual motion), and how far the
// Laplace pressure of a static sphere or cylinder scatters about its exact value.
//   speed: max_i |v_i| and (mean_i |v_i|^2)^(1/2) per observation, in units of the scene's
//          speed scale U (drop: sqrt(gamma / (rho R)); tank: sqrt(g d0)); summarised over the
//          second half of the observations ("late": after the start-up transient).
//   curvature: over the surface particles, e = P_L,i / P_exact - 1 (sphere 2 gamma / R,
//          cylinder gamma / R): its mean and its r.m.s. (bias and scatter together).
// The static-drop test of Lafaurie et al. (1994, J. Comput. Phys. 113) and Popinet (2009, J. Comput.
// Phys. 228) measures the same: max |u| of a drop at rest, in units of the capillary speed.
#pragma once
#include <string>
#include <vector>

#include "solver/io/archive.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

class SpuriousSpeed {
 public:
  explicit SpuriousSpeed(double scale = 1.0) : scale_(scale) {}
  void observe(const State& s);
  double late_max() const;  // max over the second half of the observations of max_i |v_i| / U
  double late_rms() const;  // mean over the second half of (mean_i |v_i|^2)^(1/2) / U
  double last_max() const { return max_.empty() ? 0.0 : max_.back(); }
  double last_rms() const { return rms_.empty() ? 0.0 : rms_.back(); }
  void save(Archive& ar, const std::string& prefix) const;
  void load(const Archive& ar, const std::string& prefix);

 private:
  double scale_;
  std::vector<double> max_, rms_;
};

struct CurvatureError {
  double mean = 0, rms = 0;
  long count = 0;
};
// Over the non-zero entries of the Laplace pressure field (the surface particles).
CurvatureError curvature_error(const std::vector<double>& laplace_pressure, double exact);

}  // namespace jetsph
