// incompressibility.method = "pressure": a projection method (Chorin 1968; in SPH Cummins & Rudman
// 1999, Shao & Lo 2003) whose velocity comes from a converged pressure solve, and whose drift is
// corrected by a shift that never becomes velocity.
//   predict          v* = v + dt a                      (gravity, viscosity: the effects' accelerations)
//   pressure_solve   D (v* - G psi) - alpha S psi = 0 on the free, non-surface particles, psi = dt p / rho0,
//                    p = the free surface's boundary value on surface particles (surface_pressure.hpp:
//                    the Laplace pressure, paper eq. 3, plus the viscous normal stress 2 mu n.(grad v*).n,
//                    surface_viscous_stress.hpp; twiced; Fuerstenau et al. 2020, Nair & Poeschel 2018),
//                    walls and driven particles by extrapolation (pressure_operators.hpp);
//                    GMRES (or BiCGSTAB) warm-started from the last step's pressure (the run's first solve
//                    from the surface's mean value, kColdDepth deeper), to max |dt_flow D v| <=
//                    divergence_tolerance, dt_flow the step of the flow's own limits (a rate: a step cut
//                    by max_dt or an output time is not allowed more divergence per unit time)
//   project          v = v* - G psi; surface particles take the liquid beneath them, extended to first
//                    order (or, as an option, are moved towards it by a pairwise exchange that keeps the
//                    momentum; surface_velocity.hpp)
//   advect           x += dt v
//   (emit, neighbours)
//   drift_correction the particle shift towards an even arrangement (particle_shifting.hpp), then the
//                    paper's position correction where a density passed the tolerance
//                    (position_correction.hpp), along the free surface only (Lind et al. 2012), and the
//                    velocity carried to the shifted positions (taylor_shift.hpp): zero for liquid at
//                    rest on a relaxed lattice.
// The velocity changes only by accelerations and the pressure gradient; no artificial sound speed, so
// the time step is that of the flow (time_step.hpp) and of the effects.
#pragma once
#include <memory>

#include "solver/incompressibility/krylov.hpp"
#include "solver/incompressibility/position_correction.hpp"
#include "solver/incompressibility/pressure_method.hpp"
#include "solver/incompressibility/pressure_operators.hpp"
#include "solver/incompressibility/surface_pressure.hpp"
#include "solver/incompressibility/surface_velocity.hpp"
#include "solver/io/scene.hpp"

namespace jetsph {

class PressureProjection final : public PressureMethod {
 public:
  struct Settings {
    double divergence_tolerance = 1e-4;  // max |dt_flow D v| after the solve
    int max_solver_iterations = 500;
    bool gmres = true;                   // the solve's Krylov method: GMRES, else BiCGSTAB
    double stabilisation = 1.0;          // alpha
    int surface_pressure_passes = 6;
    bool surface_pressure_twiced = true;  // 2 A^m p - A^2m p instead of A^m p
    double density_tolerance = 0.01;     // of the drift correction
    int max_corrections = 100;
    double shifting = 0.0;               // particle_shifting.hpp's A
    bool surface_viscous_stress = false;  // P_L + 2 mu n.(grad v).n at the surface
    SurfaceVelocityForm surface_velocity = SurfaceVelocityForm::extension;
  };
  explicit PressureProjection(const Settings& settings);
  static std::vector<KeySpec> schema();
  static std::vector<std::pair<std::string, Value>> effect_defaults();
  static std::unique_ptr<PressureMethod> make(const Scene& scene, const State& s);
  std::string name() const override { return "pressure"; }
  void attach(StageTimer& timer) override;
  void advance(State& s, Neighbours& nb, double dt, const std::vector<double>* surface_pressure) override;
  void correct(State& s, Neighbours& nb, double dt) override;
  bool imposes_surface_pressure() const override { return true; }
  bool needs_wall_fluid_lists() const override { return true; }
  void compact(const std::vector<std::uint8_t>& keep) override;
  void save(Archive& ar, const std::string& prefix) const override;
  void load(const Archive& ar, const std::string& prefix) override;
  // The pressure of the last solve [Pa], per fluid particle (zero on particles emitted since).
  const std::vector<double>& pressure() const { return p_; }

 private:
  void solve(State& s, const Neighbours& nb, double dt, const std::vector<double>* surface_pressure);
  static void start_from_surface_mean(const FluidParticles& f, const std::vector<std::uint8_t>& rows,
                                      const std::vector<double>& boundary, std::vector<double>& p);
  static constexpr double kColdDepth = 0.003;  // the first solve's target, relative to the tolerance
  Settings settings_;
  PressureOperators ops_;
  Krylov krylov_;
  SurfaceVelocity surface_velocity_;
  PositionCorrection correction_;
  std::vector<double> p_, boundary_, r_, x_, viscous_given_;
  SurfacePressureWork boundary_work_;
  PressureWork work_;  // psi, psi_w, G psi, u: the projection's and its products'
  std::vector<Vec3> dx_;
  StageTimer* timer_ = nullptr;
  std::size_t t_predict_ = 0, t_solve_ = 0, t_project_ = 0, t_advect_ = 0, t_drift_ = 0;
};

}  // namespace jetsph
