#include "solver/incompressibility/pressure_projection.hpp"

#include <algorithm>

#include "solver/errors.hpp"
#include "solver/incompressibility/particle_shifting.hpp"
#include "solver/incompressibility/surface_pressure.hpp"
#include "solver/incompressibility/surface_viscous_stress.hpp"
#include "solver/incompressibility/taylor_shift.hpp"

namespace jetsph {

PressureProjection::PressureProjection(const Settings& settings)
    : settings_(settings),
      surface_velocity_(settings.surface_velocity),
      correction_(settings.density_tolerance, settings.max_corrections, true) {}

std::vector<KeySpec> PressureProjection::schema() {
  return {{"incompressibility.divergence_tolerance", Type::Real, Value{1e-4}, in_range(0.0, 0.1, true),
           "largest |dt_flow div v| the pressure solve leaves: a relative volume change per step of the flow's own limits, whatever max_dt or the output times cut the step to"},
          {"incompressibility.max_solver_iterations", Type::Integer, Value{std::int64_t{500}}, in_range(1, 100000),
           "Krylov iterations per step before the step counts as unconverged (GMRES: products; BiCGSTAB: two products each)"},
          {"incompressibility.solver", Type::String, Value{std::string("gmres")}, one_of({"gmres", "bicgstab"}),
           "the pressure solve's Krylov method, Jacobi-preconditioned: gmres (restarted every 30 products, the fewest "
           "products to a tolerance) or bicgstab (two products per iteration, less memory)"},
          {"incompressibility.stabilisation", Type::Real, Value{1.0}, in_range(0.0, 100.0, true),
           "alpha of the stabiliser that holds the pressure's particle-scale modes (Rhie & Chow)"},
          {"incompressibility.surface_pressure_passes", Type::Integer, Value{std::int64_t{6}}, in_range(0, 16),
           "m, the averages A of the free surface's boundary value over neighbouring surface particles (0: unfiltered)"},
          {"incompressibility.surface_pressure_filter", Type::String, Value{std::string("twiced")},
           one_of({"average", "twiced"}),
           "average: A^m p; twiced: 2 A^m p - A^2m p bounded by the values it filters, which keeps resolved modes "
           "to second order"},
          {"incompressibility.surface_viscous_stress", Type::Boolean, Value{true}, Check{},
           "the free surface's boundary value P_L + 2 mu n.(grad v).n, the viscous normal stress of the dynamic "
           "condition (with [effects.viscosity]; true given without it is an error; false: P_L)"},
          {"incompressibility.surface_velocity", Type::String, Value{std::string("extension")},
           one_of({"extension", "exchange"}),
           "how surface particles, which have no divergence row, are tied to the liquid beneath them: extension (set "
           "to the liquid's first-order extension, its momentum not paid) or exchange (their own velocity moved "
           "towards it by a pairwise exchange that keeps the momentum; meant without the surface velocity filter: "
           "effects.surface_tension.velocity_filter = 0 and velocity_filter_linear = 0)"},
          {"incompressibility.shifting", Type::Real, Value{1.0}, in_range(0.0, 10.0),
           "A of the particle shift towards an even arrangement, -A h U dt sum (...) grad W (delta+-SPH; 0: off)"}};
}

// One principal plane pair: with two pairs, whose 45-degree planes read 65 % of a column's varicose
// response, the coarse Rayleigh-Plateau column stalls in this method (R = 5 d0: -92 % against +6 % with
// one pair, measured). The capillary time-step factor 0.37: the Laplace pressure is imposed
// explicitly, so the step must resolve the particle-scale capillary wave, dt <= 0.25 sqrt(rho h^3 /
// (2 pi gamma)) (Morris 2000), which is 0.37 sqrt(rho d0^3 / (2 pi gamma)) at the default h = 1.3 d0
// (another smoothing_ratio moves the bound as (h/d0)^1.5; the sharp cube ejects a corner at 0.45 and
// 0.5 and relaxes at 0.4; the coarse steady jet over four seeds at 0.37 as at 0.3, measured; the
// position method's displacement update damps the wave). The viscosity as the stress's
// divergence: with the surface's boundary value it carries the free surface's viscous stresses,
// normal and tangential (transposed_viscous_stress.hpp; the mode-2 drop at R = 8 d0 decays at 3.64 1/s
// against 2.94 with momentum diffusion at the capillary factor 0.3, Lamb's 5, measured). The
// curvature's normals next to a wall from the liquid alone: with the walls counted as liquid the
// normal turns towards the nozzle's end face just below the lip and the Laplace pressure there reads
// half of gamma / R (unit test TheLipOfANozzleKeepsTheAzimuthalCurvature); the gravity-free jet at
// R = 5 d0 leaves the nozzle with a fifth to a seventh of the seed and half the axis wander (measured,
// docs/validation.md).
std::vector<std::pair<std::string, Value>> PressureProjection::effect_defaults() {
  return {{"effects.surface_tension.plane_pairs", Value{std::int64_t{1}}},
          {"effects.surface_tension.capillary_factor", Value{0.37}},
          {"effects.surface_tension.curvature_normals", Value{std::string("liquid")}},
          {"effects.viscosity.form", Value{std::string("stress")}}};
}

std::unique_ptr<PressureMethod> PressureProjection::make(const Scene& scene, const State&) {
  Settings c;
  c.divergence_tolerance = scene.real("incompressibility.divergence_tolerance");
  c.max_solver_iterations = static_cast<int>(scene.integer("incompressibility.max_solver_iterations"));
  c.gmres = scene.string("incompressibility.solver") == "gmres";
  c.stabilisation = scene.real("incompressibility.stabilisation");
  c.surface_pressure_passes = static_cast<int>(scene.integer("incompressibility.surface_pressure_passes"));
  c.surface_pressure_twiced = scene.string("incompressibility.surface_pressure_filter") == "twiced";
  c.density_tolerance = scene.real("incompressibility.tolerance");
  c.max_corrections = static_cast<int>(scene.integer("incompressibility.max_iterations"));
  c.shifting = scene.real("incompressibility.shifting");
  c.surface_velocity = scene.string("incompressibility.surface_velocity") == "exchange" ? SurfaceVelocityForm::exchange
                                                                                         : SurfaceVelocityForm::extension;
  const bool viscous_stress = scene.boolean("incompressibility.surface_viscous_stress");
  c.surface_viscous_stress = viscous_stress && scene.has_effect("viscosity");
  if (viscous_stress && !c.surface_viscous_stress && scene.given("incompressibility.surface_viscous_stress"))
    scene.fail("incompressibility.surface_viscous_stress", "true needs [effects.viscosity]: without it there is no viscous stress");
  return std::make_unique<PressureProjection>(c);
}

void PressureProjection::attach(StageTimer& timer) {
  timer_ = &timer;
  t_predict_ = timer.slot("predict");
  t_solve_ = timer.slot("pressure_solve");
  t_project_ = timer.slot("project");
  t_advect_ = timer.slot("advect");
  t_drift_ = timer.slot("drift_correction");
}

void PressureProjection::advance(State& s, Neighbours& nb, double dt, const std::vector<double>* surface_pressure) {
  auto& f = s.fluid;
  const std::size_t n = f.size();
  report_ = {};
  timer_->time(t_predict_, [&] {
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      if (!f.driven[i]) f.v[i] += dt * f.a[i];
  });
  timer_->time(t_solve_, [&] { solve(s, nb, dt, surface_pressure); });
  timer_->time(t_project_, [&] {
    if (report_.products > 0) {  // else psi is the warm start, its G psi still in work_ from the residual
      ops_.extrapolate(s, nb, work_.psi, work_.psi_w, true);
      ops_.gradient(s, nb, work_.psi, work_.psi_w, work_.g);
    }
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      if (!f.driven[i]) f.v[i] -= work_.g[i];
    surface_velocity_.apply(s, nb);
  });
  timer_->time(t_advect_, [&] {
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) f.x[i] += dt * f.v[i];
  });
}

// psi = psi_fixed (boundary values, extrapolation constants) + x (the rows' unknowns): the rows
// solve A x = b, b = dt [D u0 - alpha S psi_fixed], u0 = v* - G psi_fixed. The operators are linear,
// so the residual of the warm start x0, b - A x0 = dt [D (v* - G psi0) - alpha S psi0] with
// psi0 = psi_fixed + x0, is one evaluation of the constraint.
void PressureProjection::solve(State& s, const Neighbours& nb, double dt, const std::vector<double>* surface_pressure) {
  const auto& f = s.fluid;
  const std::size_t n = f.size();
  const double c = dt / s.rho0;
  ops_.prepare(s, nb, dt, settings_.stabilisation);
  const bool cold = p_.empty();  // the run's first solve: no last pressure
  p_.resize(n, 0.0);  // particles emitted since the last solve start from 0
  if (settings_.surface_viscous_stress) {
    add_surface_viscous_stress(s, nb, ops_.correction(), surface_pressure, viscous_given_);
    surface_pressure = &viscous_given_;
  }
  surface_boundary_pressure(s, nb, ops_.rows(), surface_pressure, settings_.surface_pressure_passes,
                            settings_.surface_pressure_twiced, boundary_, boundary_work_);
  if (cold) start_from_surface_mean(f, ops_.rows(), boundary_, p_);
  work_.psi.resize(n);
  x_.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    x_[i] = ops_.row(i) ? c * p_[i] : 0.0;  // warm start: the last step's pressure
    work_.psi[i] = ops_.row(i) ? x_[i] : c * boundary_[i];
  }
  ops_.extrapolate(s, nb, work_.psi, work_.psi_w, true);
  ops_.gradient(s, nb, work_.psi, work_.psi_w, work_.g);
  work_.u.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) work_.u[i] = f.driven[i] ? f.v[i] : Vec3(f.v[i] - work_.g[i]);
  ops_.constraint(s, nb, work_.u, true, &work_.psi, &work_.g, &work_.psi_w, r_);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) r_[i] *= dt;  // r = b - A x0
  // The products work in work_: its psi, G psi and u are not needed again until the solve is done.
  const LinearOperator A = [&](const std::vector<double>& x, std::vector<double>& y) {
    ops_.apply(s, nb, x, y, work_);
  };
  // |dt D v| <= tol dt / dt_flow: the same divergence rate, so the same velocity error, at any step
  const double tolerance = settings_.divergence_tolerance * std::min(1.0, dt / s.dt_flow);
  const double target = cold ? kColdDepth * tolerance : tolerance;
  const KrylovResult k = settings_.gmres
                             ? krylov_.gmres(A, ops_.diagonal(), x_, r_, target, settings_.max_solver_iterations)
                             : krylov_.bicgstab(A, ops_.diagonal(), x_, r_, target, settings_.max_solver_iterations);
  report_.iterations = k.iterations;
  report_.products = k.products;
  report_.max_divergence = k.residual;
  report_.converged = k.residual <= tolerance;  // the cold solve's depth is a target, not a condition
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    work_.psi[i] = ops_.row(i) ? x_[i] : c * boundary_[i];
    p_[i] = work_.psi[i] / c;
  }
}

// The first solve has no last pressure: its rows start from the mean of the surface's boundary values
// (a drop's or a column's Laplace pressure, 0 in a tank) and it goes kColdDepth deeper than the
// tolerance, because the later solves start from its pressure and, where the liquid is quiet, stop at
// once and keep its error. Measured, static drop R = 9 d0, late spurious speed (rms) in sqrt(gamma/rho R)
// from the mean: 0.0065 at the tolerance and at 0.1 of it, 0.0022 (0.0010) at 0.01, 0.0019 (0.00068) at
// 0.003, 0.0018 (0.00063) at 0.001; from 0 at the tolerance 0.0022 (0.00073), where GMRES happened to
// stop 2.6 x below it. The collision's first solve: 17 products from 0, 11 / 13 / 22 from the mean.
void PressureProjection::start_from_surface_mean(const FluidParticles& f, const std::vector<std::uint8_t>& rows,
                                                 const std::vector<double>& boundary, std::vector<double>& p) {
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.surface[i] && !f.driven[i]) sum += boundary[i], ++count;
  const double mean = count > 0 ? sum / static_cast<double>(count) : 0.0;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (rows[i]) p[i] = mean;
}

void PressureProjection::correct(State& s, Neighbours& nb, double dt) {
  auto& f = s.fluid;
  timer_->time(t_drift_, [&] {
    if (settings_.shifting > 0) {  // the arrangement evened out, then the densities held
      particle_shift(s, nb, dt, settings_.shifting, dx_);
      for (std::size_t i = 0; i < f.size(); ++i) f.x[i] += dx_[i];
      nb.refresh(s);
      carry_velocity(s, nb, dx_, work_.u);  // the products' u is free after the projection
    }
    dx_ = f.x;  // the positions before the correction
    const PositionCorrectionResult r = correction_.run(s, nb);
    report_.corrections = r.corrections;
    report_.correction_products = r.products;
    report_.products += r.products;
    report_.max_error = r.max_error;
    report_.converged = report_.converged && r.converged;
    if (r.corrections == 0) return;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < f.size(); ++i) dx_[i] = s.box.minimum_image(f.x[i] - dx_[i]);
    carry_velocity(s, nb, dx_, work_.u);
  });
}

void PressureProjection::compact(const std::vector<std::uint8_t>& keep) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < p_.size() && i < keep.size(); ++i)
    if (keep[i]) p_[out++] = p_[i];
  p_.resize(out);
}

void PressureProjection::save(Archive& ar, const std::string& prefix) const { ar.put_reals(prefix + "pressure", p_); }

void PressureProjection::load(const Archive& ar, const std::string& prefix) {
  p_ = ar.reals(prefix + "pressure");
}

}  // namespace jetsph
