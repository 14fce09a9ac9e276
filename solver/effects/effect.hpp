// An effect is one piece of optional physics. It declares the stages of the step it hooks
// (a bitmask, as LAMMPS's fixes do with setmask), owns the per-particle fields it needs, and
// may limit the time step. It is built only when the scene names it: an absent effect has no
// object, no field, no loop and no entry in the timing report.
// One virtual call per stage; the pair loops inside an effect are plain code.
#pragma once
#include <limits>
#include <string>

#include "../archive.hpp"
#include "../neighbours.hpp"
#include "../state.hpp"

namespace jetsph {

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

  // True if the effect reads Neighbours::wall_fluid() (wall particles' fluid neighbours).
  virtual bool needs_wall_fluid_lists() const { return false; }

  // What a checkpoint must carry for an exact resume (counters, phases), under `prefix`; fields
  // recomputed in every step need not be saved.
  virtual void save(Archive&, const std::string& /*prefix*/) const {}
  virtual void load(const Archive&, const std::string& /*prefix*/) {}

  // Largest dt this effect allows now; infinity when it sets no limit. Its label names it in the
  // metrics "dt_binding" when it sets the step.
  virtual double time_step_limit(const State&) const { return std::numeric_limits<double>::infinity(); }
  virtual std::string time_step_label() const { return name(); }
};

}  // namespace jetsph
