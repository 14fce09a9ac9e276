#include "solver/kinds/tank.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <fmt/format.h>

namespace jetsph {

std::vector<KeySpec> Tank::schema() {
  return {{"tank.width", Type::Real, std::nullopt, positive(), "inner size along x [m]"},
          {"tank.depth", Type::Real, std::nullopt, positive(), "inner size along y [m]"},
          {"tank.height", Type::Real, std::nullopt, positive(), "liquid height along z [m]"}};
}

namespace {
// The normal projector (state.hpp) of a wall particle behind the faces x, y and z as flagged: the sum
// of those faces' n n^T.
Eigen::Matrix3d beyond_faces(bool x, bool y, bool z) {
  return Vec3(x ? 1.0 : 0.0, y ? 1.0 : 0.0, z ? 1.0 : 0.0).asDiagonal();
}
}  // namespace

void Tank::build(const Scene& scene, State& s) {
  if (!scene.has_effect("gravity"))
    scene.fail("scene.kind", "a tank needs [effects.gravity]: without it there is no hydrostatic rest to test");
  const double d0 = s.d0;
  const long nx = particles_across(scene, "tank.width", d0, 4);
  const long ny = particles_across(scene, "tank.depth", d0, 4);
  const long nz = particles_across(scene, "tank.height", d0, 4);
  const long nw = wall_layers(s);
  const long top = nz + 2 * nw;
  nx_ = nx;
  ny_ = ny;
  top_lattice_ = top_initial_ = cell_centre(nz - 1, d0);
  speed_ = SpuriousSpeed(velocity_scale(scene));
  for (long k = -nw; k < top; ++k)
    for (long j = -nw; j < ny + nw; ++j)
      for (long i = -nw; i < nx + nw; ++i) {
        const Vec3 x(cell_centre(i, d0), cell_centre(j, d0), cell_centre(k, d0));
        const bool inside = i >= 0 && i < nx && j >= 0 && j < ny && k >= 0;
        if (!inside) s.walls.add(x, beyond_faces(i < 0 || i >= nx, j < 0 || j >= ny, k < 0));
        else if (k < nz) s.fluid.add(x, Vec3::Zero(), s.next_id++);
      }
}

double Tank::velocity_scale(const Scene& scene) const {
  // Disturbances at rest move at about sqrt(g d0).
  return std::sqrt(scene.vec3("effects.gravity.acceleration").norm() * scene.real("particles.diameter"));
}

namespace {
struct Surface {
  double mean = 0, std = 0;
};
// The free surface as the top particle of every column of 2 x 2 lattice cells: it does not depend
// on which particles the centre-shift test flags at that moment, and columns one cell wide can be
// empty at the top once the particles leave the initial lattice.
constexpr double kColumn = 2.0;  // column width in particle diameters
Surface free_surface(const State& s, long nx_cells, long ny_cells) {
  const long nx = std::max(1L, nx_cells / 2), ny = std::max(1L, ny_cells / 2);
  std::vector<double> top(static_cast<std::size_t>(nx * ny), -std::numeric_limits<double>::infinity());
  for (const auto& x : s.fluid.x) {
    const long i = std::clamp(static_cast<long>(std::floor(x.x() / (kColumn * s.d0))), 0L, nx - 1);
    const long j = std::clamp(static_cast<long>(std::floor(x.y() / (kColumn * s.d0))), 0L, ny - 1);
    auto& t = top[static_cast<std::size_t>(j * nx + i)];
    t = std::max(t, x.z());
  }
  double sum = 0, sum2 = 0;
  long count = 0;
  for (double z : top) {
    if (!std::isfinite(z)) continue;
    sum += z;
    sum2 += z * z;
    ++count;
  }
  if (count == 0) return {};
  const double mean = sum / count;
  return {mean, std::sqrt(std::max(0.0, sum2 / count - mean * mean))};
}
}  // namespace

std::vector<double> Tank::observe(const State& s, const EffectList&, const Neighbours&) {
  const auto surf = free_surface(s, nx_, ny_);
  if (first_) top_initial_ = surf.mean;  // t = 0: after a relaxation, the relaxed surface
  first_ = false;
  speed_.observe(s);
  return {surf.mean, surf.std / s.d0};
}

void Tank::save(Archive& ar, const std::string& prefix) const {
  speed_.save(ar, prefix);
  ar.put_reals(prefix + "surface_start", {top_initial_, first_ ? 1.0 : 0.0});
}

void Tank::load(const Archive& ar, const std::string& prefix) {
  speed_.load(ar, prefix);
  if (!ar.has(prefix + "surface_start")) return;  // a checkpoint of 0.10.0: the lattice top
  const auto& v = ar.reals(prefix + "surface_start");
  if (v.size() != 2) throw CheckpointError("checkpoint entry '" + prefix + "surface_start' has the wrong size");
  top_initial_ = v[0];
  first_ = v[1] != 0.0;
}

void Tank::metrics(const State& s, const EffectList&, nlohmann::json& out, std::vector<std::string>& log) const {
  const auto surf = free_surface(s, nx_, ny_);
  out["surface_flatness"] = surf.std / s.d0;
  out["surface_height"] = surf.mean;
  out["surface_settling"] = (top_initial_ - surf.mean) / s.d0;  // in particle diameters, since t = 0
  out["surface_settling_from_lattice"] = (top_lattice_ - surf.mean) / s.d0;
  out["residual_speed"] = speed_.last_max();
  out["residual_speed_late"] = speed_.late_max();
  out["residual_speed_rms_late"] = speed_.late_rms();
  out["residual_kinetic_energy"] = 0.5 * speed_.last_rms() * speed_.last_rms();
  log.push_back(fmt::format("tank: at rest, the surface sank {:.3f} d0; max speed at the end {:.3g} sqrt(g d0) (over the "
                            "second half {:.3g}, r.m.s. {:.3g})",
                            (top_initial_ - surf.mean) / s.d0, speed_.last_max(), speed_.late_max(), speed_.late_rms()));
}

double Tank::speed_bound(const Scene& scene) const {
  // Free fall over the whole liquid height: nothing in a tank at rest can move faster.
  return std::sqrt(2 * scene.vec3("effects.gravity.acceleration").norm() * scene.real("tank.height"));
}

}  // namespace jetsph
