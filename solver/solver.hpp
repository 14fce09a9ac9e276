// One time step as named stages (docs/method.md):
//   surface -> prepare -> accelerate -> timestep -> [method: advance] -> emit -> neighbours
//   -> [method: correct] -> finish_velocity -> remove
// The pressure method (incompressibility.method, incompressibility/registry.hpp) moves the particles
// to t + dt and makes the liquid incompressible; its own stages ("predict", "homogenise", ... or
// "predict", "pressure_solve", ...) are entries of the timing report like the solver's.
// The neighbour lists are built once per step, after the particles moved and the inflow added its
// new ones; the corrections stay within their skin, so the same lists serve the rest of the step and
// the next step's surface, prepare and accelerate (a rebuild happens only if a correction moved a
// particle farther). Removal compacts the lists with the particles.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "solver/effects/effect.hpp"
#include "solver/incompressibility/pressure_method.hpp"
#include "solver/core/neighbours.hpp"
#include "solver/io/scene.hpp"
#include "solver/stage_timer.hpp"
#include "solver/core/state.hpp"
#include "solver/time_step.hpp"

namespace jetsph {

struct StepReport {
  MethodReport method;  // what the pressure method did
  std::size_t surface_particles = 0;
};

class Solver {
 public:
  // Takes the state built by a scene kind; effects are those the scene named plus the kind's own.
  Solver(const Scene& scene, State state, std::vector<std::unique_ptr<Effect>> effects);

  // One step, never past t_stop (output and end times).
  StepReport step(double t_stop);

  State& state() { return s_; }
  const State& state() const { return s_; }
  const std::vector<std::unique_ptr<Effect>>& effects() const { return effects_; }
  const PressureMethod& method() const { return *method_; }
  const Neighbours& neighbours() const { return nb_; }
  const StageTimer& timer() const { return timer_; }
  TimeStepLimits limits() const;  // at the current state
  const std::string& binding_limit() const { return binding_; }

  // Densities and surface flags of the initial state (for the first observation).
  void initialise();
  // Dynamic relaxation before t = 0 (scene.relaxation_time): the scene's own steps for `duration`
  // simulated seconds with every free particle's velocity zeroed after each, then t = 0, step 0 and
  // initialise(). The particles leave the lattice for the method's own equilibrium of the
  // scene (hydrostatics against the walls, a drop's surface layer), so the run starts at rest.
  struct Relaxation {
    std::int64_t steps = 0;
    double last_speed = 0;  // the largest speed of the last step before it was zeroed [m/s]
  };
  Relaxation relax(double duration);

  // Everything step() depends on: particle arrays, time, step, ids, neighbour lists' reference,
  // and every effect's own state (under "effects/<name>/"); see archive.hpp.
  // The particle mass goes with them (a relaxed arrangement rescales it): a build that resumes from
  // a checkpoint holding it needs no relaxation (older checkpoints keep the build's mass).
  void save(Archive& ar) const;
  void load(const Archive& ar);  // after initialise(); throws CheckpointError
  static bool holds_particle_mass(const Archive& ar) { return ar.has("solver/particle_mass"); }

 private:
  double choose_dt(double t_stop);
  void run_stage(std::size_t slot, unsigned stage);

  State s_;
  std::vector<std::unique_ptr<Effect>> effects_;
  std::unique_ptr<PressureMethod> method_;
  const std::vector<double>* surface_pressure_ = nullptr;  // an effect's, when the method imposes it
  Neighbours nb_;
  StageTimer timer_;
  double cfl_, max_travel_, max_dt_;
  double dt_fault_ = 1.0;  // JETSPH_FAULT=dt-times:F (fault.hpp), 1 in every normal run
  bool has_remove_ = false;  // an effect deletes particles (it reads the connected sets)
  std::string binding_;
  std::vector<std::uint8_t> keep_;  // the remove stage's marks: 0 = delete
  std::vector<std::size_t> effect_slot_;
  std::size_t t_emit_, t_neighbours_, t_surface_, t_prepare_, t_accelerate_, t_timestep_, t_finish_, t_remove_;
};

// State from a scene: kernel, mass, viscosity; particles from the kind.
State initial_state(const Scene& scene);

// particles.perturbation_seed: displaces every fluid particle by a vector of length 1e-9 d0 in a
// direction drawn from the seed (splitmix64, the same on every machine), after the kind built them.
void perturb_initial_positions(const Scene& scene, State& s);

}  // namespace jetsph
