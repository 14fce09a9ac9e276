// A scene built as `jetsph run` builds it: the scene file with its overrides, the kind's state,
// the named effects and the kind's own, the solver initialised. Everything that can be rejected
// is rejected here (InputError), before any step runs.
#pragma once
#include <memory>

#include "solver/app/cost_model.hpp"
#include "solver/app/run.hpp"
#include "solver/io/scene.hpp"
#include "solver/kinds/kind.hpp"
#include "solver/solver.hpp"

namespace jetsph {

struct Setup {
  Scene scene;
  std::unique_ptr<Kind> kind;
  std::unique_ptr<Solver> solver;
};

// relax = false: a relaxed arrangement is left as the kind's lattice (Kind::skip_relaxation), for
// estimates that need the particle count and the limits, not the arrangement, and for a resume
// whose checkpoint holds the arrangement (Solver::holds_particle_mass).
Setup set_up(const RunOptions& o, bool relax = true);

// The solver's limits on the kind's expected developed state, landed on the output times (the
// fewest equal steps per interval): cost_model.hpp.
CostEstimate expected_cost(const Scene& scene, const Kind& kind, const Solver& solver);

}  // namespace jetsph
