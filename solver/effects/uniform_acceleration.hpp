// A uniform body acceleration: a_i += g for every fluid particle.
// [effects.gravity] acceleration = [0, 0, -9.8] (paper §3: 9.8 m/s^2), and the channel's
// body_force, which drives Poiseuille flow, are both this effect under their own names.
#pragma once
#include "solver/effects/effect.hpp"
#include "solver/io/scene.hpp"

namespace jetsph {

class UniformAcceleration final : public Effect {
 public:
  UniformAcceleration(std::string name, const Vec3& g) : name_(std::move(name)), g_(g) {}
  std::string name() const override { return name_; }
  unsigned stages() const override { return kAccelerate; }
  void accelerate(State& s, const Neighbours&) override {
    auto& a = s.fluid.a;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < a.size(); ++i) a[i] += g_;
  }
  const Vec3& g() const { return g_; }

  // [effects.gravity]
  static std::vector<KeySpec> gravity_schema() {
    return {{"effects.gravity.acceleration", Type::Vector3, Value{std::vector<double>{0, 0, -9.8}}, finite_vector(),
             "g [m/s^2]"}};
  }
  static std::unique_ptr<Effect> make_gravity(const Scene& scene, const State&) {
    return std::make_unique<UniformAcceleration>("gravity", scene.vec3("effects.gravity.acceleration"));
  }

 private:
  std::string name_;
  Vec3 g_;
};

}  // namespace jetsph
