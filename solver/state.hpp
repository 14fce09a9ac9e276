// Particle state, structure of arrays. Fluid particles move; wall particles are fixed data
// (the tank, the plates, later the nozzle), a second set that is empty when a scene has none.
// Optional per-particle fields belong to the effect that needs them, not here.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "box.hpp"
#include "kernel.hpp"

namespace jetsph {

struct FluidParticles {
  std::vector<Vec3> x;              // position
  std::vector<Vec3> v;              // velocity
  std::vector<Vec3> a;              // acceleration of the current step
  std::vector<double> rho;          // kernel-sum density (rho0 on surface particles)
  std::vector<std::uint8_t> surface;  // 1 where the weighted-centre shift flags a free surface
  std::vector<std::uint8_t> near_surface;  // 1 where a surface particle lies within the support
  std::vector<Vec3> n;              // outward unit normal on surface particles, 0 elsewhere
  std::vector<std::int64_t> id;     // stable identity, survives reordering

  std::size_t size() const { return x.size(); }
  void resize(std::size_t count) {
    x.resize(count, Vec3::Zero());
    v.resize(count, Vec3::Zero());
    a.resize(count, Vec3::Zero());
    rho.resize(count, 0.0);
    surface.resize(count, 0);
    near_surface.resize(count, 0);
    n.resize(count, Vec3::Zero());
    id.resize(count, 0);
  }
  void add(const Vec3& xi, const Vec3& vi, std::int64_t idi) {
    x.push_back(xi);
    v.push_back(vi);
    a.push_back(Vec3::Zero());
    rho.push_back(0.0);
    surface.push_back(0);
    near_surface.push_back(0);
    n.push_back(Vec3::Zero());
    id.push_back(idi);
  }
};

struct WallParticles {
  std::vector<Vec3> x;
  std::vector<Vec3> v;  // wall velocity seen by viscosity (no-slip); zero for fixed walls
  std::size_t size() const { return x.size(); }
  void add(const Vec3& xi) {
    x.push_back(xi);
    v.push_back(Vec3::Zero());
  }
};

struct State {
  FluidParticles fluid;
  WallParticles walls;
  Box box;
  CubicSpline kernel;
  double d0 = 0;     // particle diameter (lattice spacing)
  double rho0 = 0;   // reference density
  double m = 0;      // particle mass, calibrated so a full lattice has rho = rho0
  double mu = 0;     // dynamic viscosity rho0 * nu
  double t = 0;
  double dt = 0;     // the step just taken
  std::int64_t step = 0;
  std::int64_t next_id = 0;
};

}  // namespace jetsph
