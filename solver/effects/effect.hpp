// An effect is one piece of optional physics. It declares the stages of the step it hooks
// (a bitmask, as LAMMPS's fixes do with setmask), owns the per-particle fields it needs, and
// may limit the time step. It is built only when the scene names it: an absent effect has no
// object, no field, no loop and no entry in the timing report.
// One virtual call per stage; the pair loops inside an effect are plain code.
#pragma once
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "solver/io/archive.hpp"
#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

// The largest dt an effect allows now, and the name it has in the metrics "dt_binding" when it
// sets the step; infinity when it sets none.
struct TimeStepLimit {
  double dt = std::numeric_limits<double>::infinity();
  std::string label;
};

// A per-particle field an effect writes to every frame: one value per fluid particle, this step's.
struct FrameField {
  std::string name;
  const std::vector<double>* values;
};

enum Stage : unsigned {
  kEmit = 1u << 0,        // add particles, set inlet velocities (after predict: at the positions of t + dt)
  kPrepare = 1u << 1,     // geometry an effect needs before forces (curvature, P_L)
  kAccelerate = 1u << 2,  // add to State::fluid.a
  kRemove = 1u << 3,      // mark particles for deletion (the solver removes them)
  kFinishVelocity = 1u << 4,  // adjust the step's final velocities (after the projection)
};

class Effect {
 public:
  virtual ~Effect() = default;
  virtual std::string name() const = 0;  // key in stage_seconds and metrics "effects"
  virtual unsigned stages() const = 0;

  virtual void emit(State&) {}
  virtual void prepare(State&, const Neighbours&) {}
  virtual void accelerate(State&, const Neighbours&) {}
  virtual void finish_velocity(State&, const Neighbours&) {}
  // keep has one entry per fluid particle, all 1: set 0 for those to delete.
  virtual void remove(const State&, const Neighbours&, std::vector<std::uint8_t>& /*keep*/) {}

  // The pressure this effect gives the free surface (one value per fluid particle, this step's;
  // the surface tension's Laplace pressure), or nullptr. A pressure method that imposes it as its
  // boundary value calls impose_surface_pressure() at set-up: the effect must then not apply it as a
  // force of its own.
  virtual const std::vector<double>* surface_pressure() const { return nullptr; }
  virtual void impose_surface_pressure() {}

  // True if the effect reads Neighbours::wall_fluid() (wall particles' fluid neighbours).
  virtual bool needs_wall_fluid_lists() const { return false; }

  // What a checkpoint must carry for an exact resume (counters, phases), under `prefix`; fields
  // recomputed in every step need not be saved.
  virtual void save(Archive&, const std::string& /*prefix*/) const {}
  virtual void load(const Archive&, const std::string& /*prefix*/) {}

  virtual TimeStepLimit time_step_limit(const State&) const { return {}; }

  // The fields this effect writes into frames (frames.hpp), by name: computed in prepare(), one
  // value per particle then; the step's removals compact them (compact_frame_fields), and the
  // particles emitted after prepare() come after them.
  virtual std::vector<FrameField> frame_fields() const { return {}; }
  virtual void compact_frame_fields(const std::vector<std::uint8_t>& /*keep*/) {}
};

// The field `name` of the first effect that has one, or nullptr.
inline const std::vector<double>* effect_field(const std::vector<std::unique_ptr<Effect>>& effects,
                                               const std::string& name) {
  for (const auto& e : effects)
    for (const auto& f : e->frame_fields())
      if (f.name == name) return f.values;
  return nullptr;
}

}  // namespace jetsph
