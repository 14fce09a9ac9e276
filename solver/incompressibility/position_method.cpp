#include "solver/incompressibility/position_method.hpp"

namespace jetsph {

PositionMethod::PositionMethod(double tolerance, int max_corrections, bool project_velocity,
                               bool velocity_from_displacement)
    : correction_(tolerance, max_corrections), projection_(tolerance), project_velocity_(project_velocity),
      velocity_from_displacement_(velocity_from_displacement) {}

std::vector<KeySpec> PositionMethod::schema() {
  return {{"incompressibility.project_velocity", Type::Boolean, Value{true}, Check{},
           "after the position correction, also remove the velocity's density rate (DFSPH)"},
          {"incompressibility.velocity_update", Type::String, Value{std::string("displacement")},
           one_of({"displacement", "predicted"}),
           "displacement: v = (x_corrected - x_old) / dt (the paper); predicted: v keeps v + dt a and the position "
           "correction only shifts particles (needs project_velocity, which then makes v divergence-free)"}};
}

std::unique_ptr<PressureMethod> PositionMethod::make(const Scene& scene, const State&) {
  const bool project = scene.boolean("incompressibility.project_velocity");
  const bool displacement = scene.string("incompressibility.velocity_update") == "displacement";
  if (!displacement && !project)
    scene.fail("incompressibility.velocity_update",
               "\"predicted\" needs incompressibility.project_velocity = true (nothing else would keep v divergence-free)");
  return std::make_unique<PositionMethod>(scene.real("incompressibility.tolerance"),
                                          static_cast<int>(scene.integer("incompressibility.max_iterations")),
                                          project, displacement);
}

void PositionMethod::attach(StageTimer& timer) {
  timer_ = &timer;
  t_predict_ = timer.slot("predict");
  t_homogenise_ = timer.slot("homogenise");
  t_correct_ = timer.slot("correct");
  t_project_ = timer.slot("project_velocity");
}

// v* = v + dt a, x* = x + dt v*; driven particles move with the velocity their owner set.
void PositionMethod::advance(State& s, Neighbours&, double dt, const std::vector<double>*) {
  auto& f = s.fluid;
  timer_->time(t_predict_, [&] {
    x_old_.resize(f.size());
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < f.size(); ++i) {
      x_old_[i] = f.x[i];
      if (!f.driven[i]) f.v[i] += dt * f.a[i];
      f.x[i] += dt * f.v[i];
    }
  });
}

void PositionMethod::correct(State& s, Neighbours& nb, double dt) {
  auto& f = s.fluid;
  report_ = {};
  PositionCorrectionResult r;
  timer_->time(t_homogenise_, [&] { r = correction_.run(s, nb); });
  report_.iterations = report_.corrections = r.corrections;
  report_.products = r.products;
  report_.max_error = r.max_error;
  report_.converged = r.converged;
  // v = (x - x_old) / dt of every free particle that was there at predict; driven ones keep the
  // velocity their owner set (emitted ones included).
  if (velocity_from_displacement_)
    timer_->time(t_correct_, [&] {
      const double inv_dt = 1.0 / dt;
      const std::size_t moved = std::min(x_old_.size(), f.size());
#pragma omp parallel for schedule(static)
      for (std::size_t i = 0; i < moved; ++i)
        if (!f.driven[i]) f.v[i] = inv_dt * s.box.minimum_image(f.x[i] - x_old_[i]);
    });
  if (project_velocity_)  // the correction left the lists and support pairs of these positions
    timer_->time(t_project_, [&] { report_.products += projection_.run(s, nb, dt); });
}

}  // namespace jetsph
