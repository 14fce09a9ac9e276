// incompressibility.method = "position": the paper's density homogenisation (Takashima et al. §2.1).
//   predict           v* = v + dt a,  x* = x + dt v*
//   (emit, neighbours)
//   homogenise        positions corrected until every density is within the tolerance
//                     (position_correction.hpp)
//   correct           v = (x - x_old) / dt                         (velocity_update = "displacement")
//   project_velocity  the density rate removed from v (rate_projection.hpp; project_velocity = true)
// velocity_update = "predicted" keeps v* and lets the correction only shift the particles; the
// projection then makes v* divergence-free (it needs project_velocity). Every correction of δ in
// "displacement" also adds δ/dt to the velocity: the method's noise floor (docs/method.md).
#pragma once
#include <memory>

#include "solver/incompressibility/position_correction.hpp"
#include "solver/incompressibility/pressure_method.hpp"
#include "solver/incompressibility/rate_projection.hpp"
#include "solver/io/scene.hpp"

namespace jetsph {

class PositionMethod final : public PressureMethod {
 public:
  PositionMethod(double tolerance, int max_corrections, bool project_velocity, bool velocity_from_displacement);
  static std::vector<KeySpec> schema();
  static std::unique_ptr<PressureMethod> make(const Scene& scene, const State& s);
  std::string name() const override { return "position"; }
  void attach(StageTimer& timer) override;
  void advance(State& s, Neighbours& nb, double dt, const std::vector<double>* surface_pressure) override;
  void correct(State& s, Neighbours& nb, double dt) override;

 private:
  PositionCorrection correction_;
  RateProjection projection_;
  bool project_velocity_, velocity_from_displacement_;
  std::vector<Vec3> x_old_;
  StageTimer* timer_ = nullptr;
  std::size_t t_predict_ = 0, t_homogenise_ = 0, t_correct_ = 0, t_project_ = 0;
};

}  // namespace jetsph
