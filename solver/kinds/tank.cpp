#include "tank.hpp"

#include <cmath>

namespace jetsph {

std::vector<KeySpec> Tank::schema() {
  return {{"tank.width", Type::Real, std::nullopt, positive(), "inner size along x [m]"},
          {"tank.depth", Type::Real, std::nullopt, positive(), "inner size along y [m]"},
          {"tank.height", Type::Real, std::nullopt, positive(), "liquid height along z [m]"}};
}

void Tank::build(const Scene& scene, State& s) {
  if (!scene.has_effect("gravity"))
    scene.fail("scene.kind", "a tank needs [effects.gravity]: without it there is no hydrostatic rest to test");
  const double d0 = s.d0;
  const long nx = particles_across(scene, "tank.width", d0, 4);
  const long ny = particles_across(scene, "tank.depth", d0, 4);
  const long nz = particles_across(scene, "tank.height", d0, 4);
  const long nw = wall_layers(s);
  const long top = nz + 2 * nw;
  height_ = static_cast<double>(nz) * d0;
  for (long k = -nw; k < top; ++k)
    for (long j = -nw; j < ny + nw; ++j)
      for (long i = -nw; i < nx + nw; ++i) {
        const Vec3 x(cell_centre(i, d0), cell_centre(j, d0), cell_centre(k, d0));
        const bool inside = i >= 0 && i < nx && j >= 0 && j < ny && k >= 0;
        if (!inside) s.walls.add(x);
        else if (k < nz) s.fluid.add(x, Vec3::Zero(), s.next_id++);
      }
}

double Tank::velocity_scale(const Scene& scene) const {
  return std::sqrt(9.8 * scene.real("particles.diameter"));  // disturbances at rest
}

namespace {
struct Surface {
  double mean = 0, std = 0;
};
Surface free_surface(const State& s) {
  double sum = 0, sum2 = 0;
  long count = 0;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    if (!s.fluid.surface[i] || s.fluid.n[i].z() < std::sqrt(0.5)) continue;
    const double z = s.fluid.x[i].z();
    sum += z;
    sum2 += z * z;
    ++count;
  }
  if (count == 0) return {};
  const double mean = sum / count;
  return {mean, std::sqrt(std::max(0.0, sum2 / count - mean * mean))};
}
}  // namespace

std::vector<double> Tank::observe(const State& s) {
  const auto surf = free_surface(s);
  return {surf.mean, surf.std / s.d0};
}

void Tank::metrics(const State& s, nlohmann::json& out) const {
  const auto surf = free_surface(s);
  out["surface_flatness"] = surf.std / s.d0;
  out["surface_height"] = surf.mean;
  out["liquid_height_initial"] = height_;
}

}  // namespace jetsph
