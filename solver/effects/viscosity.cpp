#include "solver/effects/viscosity.hpp"

#include <limits>

#include "solver/effects/transposed_viscous_stress.hpp"

namespace jetsph {

std::vector<KeySpec> Viscosity::schema() {
  return {{"effects.viscosity.form", Type::String, Value{std::string("diffusion")}, one_of({"diffusion", "stress"}),
           "diffusion: momentum diffusion, Morris's form (the paper's); stress: the divergence of the whole viscous "
           "stress mu (grad v + grad v^T), which carries the free surface's stress-free condition (the pressure "
           "method's default)"}};
}

std::unique_ptr<Effect> Viscosity::make(const Scene& scene, const State& s) {
  const Form form = scene.string("effects.viscosity.form") == "stress" ? Form::stress : Form::diffusion;
  return std::make_unique<Viscosity>(s, form);
}

void Viscosity::accelerate(State& s, const Neighbours& nb) {
  mirror_wall_velocities(s, nb);
  diffuse_momentum(s, nb);
  if (form_ == Form::stress) add_transposed_viscous_stress(s, nb, vw_, tau_);
}

void Viscosity::mirror_wall_velocities(const State& s, const Neighbours& nb) {
  const auto& x = s.fluid.x;
  const auto& v = s.fluid.v;
  const auto& WF = nb.wall_fluid();
  vw_.resize(s.walls.size());
#pragma omp parallel for schedule(static)
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    double sumW = 0;
    Vec3 sumWv = Vec3::Zero();
    for (std::uint32_t k = WF.begin(w); k < WF.end(w); ++k) {
      const std::uint32_t j = WF.index[k];
      const double W = s.kernel.W(s.box.minimum_image(s.walls.x[w] - x[j]).norm());
      sumW += W;
      sumWv += W * v[j];
    }
    vw_[w] = sumW > 0 ? Vec3(2.0 * s.walls.v[w] - sumWv / sumW) : s.walls.v[w];
  }
}

void Viscosity::diffuse_momentum(State& s, const Neighbours& nb) const {
  const auto& v = s.fluid.v;
  const auto& rho = s.fluid.rho;
  auto& a = s.fluid.a;
  const SupportPairs& P = nb.support();
  const double two_mu_m = 2.0 * s.mu * s.m;  // (mu_i + mu_j) m, one fluid
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < v.size(); ++i) {
    Vec3 sum = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      const double r2 = P.x(k).squaredNorm();
      const double xgradW = P.g(k) * r2;  // x_ij . grad_i W_ij
      sum += (xgradW / (rho[j] * (r2 + eta2_))) * (v[i] - v[j]);
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      const std::uint32_t w = P.w(k);
      const double r2 = P.wall_x(k).squaredNorm();
      sum += (P.wall_g(k) * r2 / (s.rho0 * (r2 + eta2_))) * (v[i] - vw_[w]);
    }
    a[i] += (two_mu_m / rho[i]) * sum;
  }
}

TimeStepLimit Viscosity::time_step_limit(const State& s) const {
  const double nu = s.mu / s.rho0;
  return {nu > 0 ? 0.125 * s.d0 * s.d0 / nu : std::numeric_limits<double>::infinity(), "viscous"};
}

}  // namespace jetsph
