// A pressure method makes the liquid incompressible: one class per method, chosen by
// incompressibility.method and built by registry.hpp (as the effects are). The step calls it twice:
//   advance   after the time step is chosen: the particles to t + dt (velocities and positions),
//   correct   after the inflow emitted and the neighbour lists were refreshed for the new positions.
// Its stages are its own entries in the timing report; its state for an exact resume goes into the
// checkpoint under "method/<name>/"; what it did is reported in a method-neutral form (metrics
// pressure_*).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"
#include "solver/io/archive.hpp"
#include "solver/stage_timer.hpp"

namespace jetsph {

struct MethodReport {
  int iterations = 0;         // position: Gauss-Newton corrections; pressure: Krylov iterations of its solve
  int products = 0;           // products with the methods' system matrices, every solve of the step
  int corrections = 0;        // position corrections applied (both methods)
  int correction_products = 0;  // the products of those corrections (part of products)
  double max_error = 0;       // the largest density error |C_i| at the end of the step
  double max_divergence = 0;  // pressure: the solve's largest |dt div v| residual; position: 0
  bool converged = false;     // every solve of the step reached its tolerance
};

class PressureMethod {
 public:
  virtual ~PressureMethod() = default;
  virtual std::string name() const = 0;
  // Creates the method's timing slots (at set-up, never inside the step).
  virtual void attach(StageTimer& timer) = 0;
  // surface_pressure: the pressure the free surface carries (the Laplace pressure of the surface
  // tension effect, one value per fluid particle), or nullptr when no effect has one.
  virtual void advance(State& s, Neighbours& nb, double dt, const std::vector<double>* surface_pressure) = 0;
  virtual void correct(State& s, Neighbours& nb, double dt) = 0;
  const MethodReport& report() const { return report_; }
  // True if the method imposes the surface pressure as its boundary value: an effect that has one
  // must then not apply it as a force of its own.
  virtual bool imposes_surface_pressure() const { return false; }
  virtual bool needs_wall_fluid_lists() const { return false; }
  // Particles with keep[i] == 0 were removed (FluidParticles::compact).
  virtual void compact(const std::vector<std::uint8_t>& /*keep*/) {}
  virtual void save(Archive&, const std::string& /*prefix*/) const {}
  virtual void load(const Archive&, const std::string& /*prefix*/) {}

 protected:
  MethodReport report_;
};

}  // namespace jetsph
