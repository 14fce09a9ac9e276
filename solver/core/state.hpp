// Particle state, structure of arrays. Fluid particles move; wall particles are fixed data
// (the tank, the plates, later the nozzle), a second set that is empty when a scene has none.
// Optional per-particle fields belong to the effect that needs them, not here.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "solver/core/box.hpp"
#include "solver/core/kernel.hpp"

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
  // 1 where the motion is prescribed (the liquid inside a nozzle): such a particle moves with the
  // velocity its owner sets, ignores forces, counts in the density and shift sums of the others,
  // and is never moved by the homogenisation (like a moving wall).
  std::vector<std::uint8_t> driven;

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
    driven.resize(count, 0);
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
    driven.push_back(0);
  }
  // Releases the room the arrays grew into while a scene was built particle by particle.
  void shrink_to_fit() {
    for (auto* q : {&x, &v, &a, &n}) q->shrink_to_fit();
    for (auto* q : {&surface, &near_surface, &driven}) q->shrink_to_fit();
    rho.shrink_to_fit();
    id.shrink_to_fit();
  }
  // Removes every particle with keep[i] == 0, preserving the order of the others.
  void compact(const std::vector<std::uint8_t>& keep) {
    std::size_t out = 0;
    for (std::size_t i = 0; i < size(); ++i) {
      if (!keep[i]) continue;
      x[out] = x[i];
      v[out] = v[i];
      a[out] = a[i];
      rho[out] = rho[i];
      surface[out] = surface[i];
      near_surface[out] = near_surface[i];
      n[out] = n[i];
      id[out] = id[i];
      driven[out] = driven[i];
      ++out;
    }
    resize(out);
  }
};

// A wall particle's normal projector N: n n^T of the face it lies behind, the sum over the faces at an
// edge or a corner, the identity (a solid block) where its kind does not say. The wall is impermeable
// along N only: the divergence of the pressure solve sees the liquid's velocity relative to the wall
// through N (u_w - u_i), so that liquid sliding past the end of a wall (a nozzle's lip) is not read as
// flowing into it. The kind builds it with the wall; checkpoints do not carry it.
struct WallParticles {
  std::vector<Vec3> x;
  std::vector<Vec3> v;  // wall velocity seen by viscosity (no-slip); zero for fixed walls
  std::vector<Eigen::Matrix3d> normal_projector;
  std::size_t size() const { return x.size(); }
  void add(const Vec3& xi, const Eigen::Matrix3d& N = Eigen::Matrix3d::Identity()) {
    x.push_back(xi);
    v.push_back(Vec3::Zero());
    normal_projector.push_back(N);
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
  double dt = 0;     // the step being taken (set once chosen), after it the step just taken
  double dt_flow = 0;  // the largest step the flow's own limits allow (cfl, force, travel, effects),
                       // before time.max_dt and the landing on output times cut it; dt where none binds
  std::int64_t step = 0;
  std::int64_t next_id = 0;
};

}  // namespace jetsph
