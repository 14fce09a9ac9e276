// LiquidBodies (liquid_bodies.hpp): internal forces must not move a body's centre of mass.
// Exact references: after remove_mean the per-mass quantity sums to zero over every free body
// (to rounding, 1e-12 of the sum of magnitudes), each particle is shifted by its body's mean, a
// particle within the kernel support but beyond the drop-counting link belongs to its neighbour's
// body, and a body held by driven particles keeps the sum's component along their velocity.
#include <gtest/gtest.h>

#include <random>

#include "tests/unit/lattice.hpp"
#include "solver/core/liquid_bodies.hpp"
#include "solver/core/neighbours.hpp"

using namespace jetsph;

namespace {
void add_block(State& s, const Vec3& corner, int n, bool driven = false) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        s.fluid.add(corner + s.d0 * Vec3(i, j, k), Vec3::Zero(), s.next_id++);
        s.fluid.driven.back() = driven;
      }
}

std::vector<Vec3> random_field(std::size_t n) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> q(n);
  for (auto& v : q) v = Vec3(u(gen), u(gen), u(gen));
  return q;
}

// The bodies of s, and a random per-mass field before (q0) and after remove_mean (q).
struct Removed {
  LiquidBodies bodies;
  std::vector<Vec3> q0, q;
};
Removed remove_from_random(State& s) {
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  Removed r;
  r.bodies.find(s, nb);
  r.q0 = random_field(s.fluid.size());
  r.q = r.q0;
  r.bodies.remove_mean(s, r.q);
  return r;
}

Vec3 sum_over(const State& s, const std::vector<Vec3>& q, std::size_t from, std::size_t to, bool free_only) {
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = from; i < to; ++i)
    if (!free_only || !s.fluid.driven[i]) sum += q[i];
  return sum;
}
}  // namespace

TEST(LiquidBodies, TwoDropsEachKeepTheirMomentumAndALiftedParticleStaysWithItsDrop) {
  State s = test::empty_state();
  add_block(s, Vec3::Zero(), 4);                      // body A: particles 0..63
  const double gap = 2.0;                             // beyond 1.5 d0 (clusters.hpp), inside 2h = 2.6 d0
  s.fluid.add(s.d0 * Vec3(1, 1, 3 + gap), Vec3::Zero(), s.next_id++);  // particle 64, above A's top face
  add_block(s, s.d0 * Vec3(20, 0, 0), 4);             // body B: particles 65..128, far away
  const auto [bodies, q0, q] = remove_from_random(s);
  EXPECT_EQ(bodies.count(), 2u);
  EXPECT_LT(sum_over(s, q, 0, 65, false).norm(), 1e-12 * 65 * 3);
  EXPECT_LT(sum_over(s, q, 65, 129, false).norm(), 1e-12 * 64 * 3);
  const Vec3 meanA = sum_over(s, q0, 0, 65, false) / 65.0, meanB = sum_over(s, q0, 65, 129, false) / 64.0;
  for (std::size_t i = 0; i < 65; ++i) EXPECT_LT((q0[i] - q[i] - meanA).norm(), 1e-12);
  for (std::size_t i = 65; i < 129; ++i) EXPECT_LT((q0[i] - q[i] - meanB).norm(), 1e-12);
}

TEST(LiquidBodies, AJetOnItsNozzleKeepsTheAxialPartOnly) {
  State s = test::empty_state();
  add_block(s, Vec3::Zero(), 3, /*driven=*/true);     // the nozzle's liquid, moving down
  add_block(s, s.d0 * Vec3(0, 0, -3), 3);             // the free column below, touching it
  for (std::size_t i = 0; i < s.fluid.size(); ++i)
    if (s.fluid.driven[i]) s.fluid.v[i] = Vec3(0, 0, -0.4);
  const auto [bodies, q0, q] = remove_from_random(s);
  ASSERT_EQ(bodies.count(), 1u);
  const Vec3 before = sum_over(s, q0, 0, s.fluid.size(), true), after = sum_over(s, q, 0, s.fluid.size(), true);
  EXPECT_NEAR(after.x(), 0.0, 1e-12);
  EXPECT_NEAR(after.y(), 0.0, 1e-12);
  EXPECT_NEAR(after.z(), before.z(), 1e-12);
  for (std::size_t i = 0; i < s.fluid.size(); ++i)
    if (s.fluid.driven[i]) EXPECT_EQ(q[i], q0[i]) << "driven particles are not changed";
}
