// A scene built for a benchmark as `jetsph run` builds it (kind, effects, the kind's own effects,
// solver, initialise); `grow` may add particles before the solver is made.
#pragma once
#include <memory>
#include <string>

#include "solver/effects/registry.hpp"
#include "solver/kinds/registry.hpp"
#include "solver/solver.hpp"

namespace bench {

struct Built {
  jetsph::Scene scene;
  std::unique_ptr<jetsph::Kind> kind;
  std::unique_ptr<jetsph::Solver> solver;
};

// Builds a scene as `jetsph run` would; `grow` may add particles before the solver is made.
template <class Grow>
inline Built build(const std::string& text, Grow&& grow) {
  Built b{jetsph::Scene::parse(text, "benchmark"), nullptr, nullptr};
  b.kind = jetsph::make_kind(b.scene.kind());
  jetsph::State s = jetsph::initial_state(b.scene);
  b.kind->build(b.scene, s);
  grow(s);
  auto effects = jetsph::make_effects(b.scene, s);
  for (auto& e : b.kind->own_effects(b.scene, s)) effects.push_back(std::move(e));
  b.solver = std::make_unique<jetsph::Solver>(b.scene, std::move(s), std::move(effects));
  b.solver->initialise();
  return b;
}

inline Built build(const std::string& text) {
  return build(text, [](jetsph::State&) {});
}

}  // namespace bench
