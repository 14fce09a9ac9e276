// The cell-linked list must find exactly the pairs a brute-force search finds: on random and
// lattice sets, with empty cells, particles exactly on cell borders, periodic images, walls.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <random>

#include "solver/errors.hpp"

#include "tests/unit/lattice.hpp"
#include "solver/core/neighbours.hpp"

using namespace jetsph;

namespace {
void expect_same(const NeighbourList& a, const NeighbourList& b, const char* what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  for (std::size_t i = 0; i < a.rows(); ++i) {
    std::vector<std::uint32_t> x(a.index.begin() + a.begin(i), a.index.begin() + a.end(i));
    std::vector<std::uint32_t> y(b.index.begin() + b.begin(i), b.index.begin() + b.end(i));
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    ASSERT_EQ(x, y) << what << ": particle " << i;
  }
}

void check_against_brute_force(State& s, const char* what) {
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  expect_same(nb.fluid(), brute_force_neighbours(s, s.fluid.x, true, nb.radius()), what);
  expect_same(nb.wall(), brute_force_neighbours(s, s.walls.x, false, nb.radius()), what);
  EXPECT_GT(nb.fluid().pairs(), 0u) << what;
}
}  // namespace

TEST(Neighbours, RandomSetWithEmptyCellsAndWalls) {
  State s = test::empty_state();
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(0, 12e-3);
  for (int i = 0; i < 600; ++i) s.fluid.add(Vec3(u(gen), u(gen), 0.3 * u(gen)), Vec3::Zero(), i);
  for (int i = 0; i < 300; ++i) s.walls.add(Vec3(u(gen), u(gen), -1e-3 - 0.1 * u(gen)));
  // A far cluster: empty cells in between.
  for (int i = 0; i < 20; ++i) s.fluid.add(Vec3(0.1 + 1e-4 * i, 0.1, 0.1), Vec3::Zero(), 1000 + i);
  check_against_brute_force(s, "random");
}

TEST(Neighbours, LatticeOnCellBorders) {
  State s = test::empty_state();
  Neighbours probe(s, kSkinRatio * s.d0);
  const double c = 0.5 * probe.radius();  // every second particle exactly on a cell border
  for (int i = -6; i < 7; ++i)
    for (int j = -6; j < 7; ++j)
      for (int k = -6; k < 7; ++k) s.fluid.add(c * Vec3(i, j, k), Vec3::Zero(), s.next_id++);
  for (int i = -6; i < 7; ++i)
    for (int j = -6; j < 7; ++j) s.walls.add(c * Vec3(i, j, -7));
  check_against_brute_force(s, "borders");
}

TEST(Neighbours, PeriodicLatticeAndJitter) {
  for (double jitter : {0.0, 0.4}) {
    State s = test::lattice(9, true, jitter);
    for (auto& x : s.fluid.x) s.box.wrap(x);
    check_against_brute_force(s, jitter > 0 ? "periodic jittered" : "periodic lattice");
  }
}

TEST(Neighbours, RebuildWhenParticlesLeaveTheSkin) {
  State s = test::lattice(6, false);
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  s.fluid.x[0].x() += 0.1 * s.d0;  // inside skin/2 = 0.15 d0
  EXPECT_TRUE(nb.valid_for(s));
  s.fluid.x[0].x() += 0.1 * s.d0;
  EXPECT_FALSE(nb.valid_for(s));
  nb.ensure(s);
  expect_same(nb.fluid(), brute_force_neighbours(s, s.fluid.x, true, nb.radius()), "after move");
}

TEST(Neighbours, ListsGrowWithADenserSetAndKeepTheirOrderForAnyThreadCount) {
  // The lists are written in place into per-thread regions (neighbours.cpp); a set that needs more
  // room than the last build's must regrow them and still list every pair, and the rows (their
  // order too, which fixes every sum) must not depend on the thread count.
  State s = test::lattice(8, false);
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  const std::size_t pairs_before = nb.fluid().pairs();
  const std::size_t n = s.fluid.size();
  for (std::size_t i = 0; i < n; i += 2) s.fluid.add(s.fluid.x[i] + 0.5 * s.d0 * Vec3(1, 1, 1), Vec3::Zero(), s.next_id++);
  nb.invalidate();
  nb.ensure(s);
  EXPECT_GT(nb.fluid().pairs(), pairs_before * 5 / 4);
  expect_same(nb.fluid(), brute_force_neighbours(s, s.fluid.x, true, nb.radius()), "denser");
  auto rows = [](const NeighbourList& l) {
    std::vector<std::vector<std::uint32_t>> out;
    for (std::size_t i = 0; i < l.rows(); ++i) out.emplace_back(l.index.begin() + l.begin(i), l.index.begin() + l.end(i));
    return out;
  };
  const auto two = rows(nb.fluid());
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  Neighbours single(s, kSkinRatio * s.d0);
  single.build(s);
  omp_set_num_threads(threads);
  EXPECT_EQ(rows(single.fluid()), two);
}

TEST(Neighbours, ShortPeriodIsAnInputError) {
  State s = test::lattice(5, true);  // 5 d0 < 3 neighbour radii
  EXPECT_THROW(Neighbours nb(s, kSkinRatio * s.d0), InputError);
}

TEST(Neighbours, CompactedListsEqualARebuildWithoutTheRemovedParticles) {
  // Removal compacts the lists instead of rebuilding them (Neighbours::compact): every row, in its
  // order (which fixes every sum), must equal the row a build from the compacted positions gives,
  // fluid-fluid, fluid-wall and wall-fluid alike. Reference: that build, exact.
  State s = test::lattice(8, false, 0.3);
  for (int i = -4; i < 12; ++i)
    for (int j = -4; j < 12; ++j) s.walls.add(s.d0 * Vec3(i, j, -1.5));
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.request_wall_fluid();
  nb.build(s);
  std::vector<std::uint8_t> keep(s.fluid.size(), 1);
  for (std::size_t i = 0; i < keep.size(); i += 3) keep[i] = 0;
  s.fluid.compact(keep);
  nb.compact(keep);
  EXPECT_TRUE(nb.valid_for(s));
  Neighbours fresh(s, kSkinRatio * s.d0);
  fresh.request_wall_fluid();
  fresh.build(s);
  auto rows = [](const NeighbourList& l) {
    std::vector<std::vector<std::uint32_t>> out;
    for (std::size_t i = 0; i < l.rows(); ++i) out.emplace_back(l.index.begin() + l.begin(i), l.index.begin() + l.end(i));
    return out;
  };
  EXPECT_EQ(rows(nb.fluid()), rows(fresh.fluid()));
  EXPECT_EQ(rows(nb.wall()), rows(fresh.wall()));
  EXPECT_EQ(rows(nb.wall_fluid()), rows(fresh.wall_fluid()));
  EXPECT_GT(nb.fluid().pairs(), 0u);
}

namespace {
// A support pair as stored: its neighbour, W, g and x_ij, each as the solver reads it.
struct StoredPair {
  std::uint32_t j;
  double W, g;
  Vec3 x;
  bool operator==(const StoredPair&) const = default;
};

std::vector<std::vector<StoredPair>> support_rows(const SupportPairs& P, bool walls) {
  std::vector<std::vector<StoredPair>> out(P.rows());
  for (std::size_t i = 0; i < P.rows(); ++i) {
    if (walls)
      for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k)
        out[i].push_back({P.w(k), P.wall_W(k), P.wall_g(k), P.wall_x(k)});
    else
      for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) out[i].push_back({P.j(k), P.W(k), P.g(k), P.x(k)});
  }
  return out;
}

// The pairs closer than the support by brute force, with the kernel's values rounded as stored.
std::vector<std::vector<StoredPair>> brute_force_support(const State& s, const std::vector<Vec3>& xj, bool same_set) {
  std::vector<std::vector<StoredPair>> out(s.fluid.size());
  for (std::size_t i = 0; i < s.fluid.size(); ++i)
    for (std::size_t j = 0; j < xj.size(); ++j) {
      const Vec3 xij = s.box.minimum_image(s.fluid.x[i] - xj[j]);
      if ((same_set && j == i) || xij.squaredNorm() >= s.kernel.support * s.kernel.support) continue;
      double w, g;
      s.kernel.values(xij.norm(), w, g);
      out[i].push_back({static_cast<std::uint32_t>(j), static_cast<float>(w), static_cast<float>(g), xij.cast<float>().cast<double>()});
    }
  return out;  // each row in the order of j
}

auto sorted_by_j(std::vector<std::vector<StoredPair>> rows) {
  for (auto& row : rows) std::sort(row.begin(), row.end(), [](const auto& a, const auto& b) { return a.j < b.j; });
  return rows;
}
}  // namespace

TEST(SupportPairs, AreTheListedPairsInsideTheSupportWithTheirKernelAndTheSameRowsForAnyThreadCount) {
  // The support pairs are built in one pass, each thread writing its block of rows into a region
  // sized by its listed pairs (support_pairs.hpp). Reference: a brute-force search with the kernel
  // evaluated directly, W, g and x_ij rounded to single precision as stored, exact; the rows, in
  // their order (which fixes every sum), the same for 1, 2 and 3 threads. A random set with walls
  // and empty cells, and a periodic jittered lattice.
  State random = test::empty_state();
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(0, 8e-3);
  for (int i = 0; i < 500; ++i) random.fluid.add(Vec3(u(gen), u(gen), 0.3 * u(gen)), Vec3::Zero(), i);
  for (int i = 0; i < 200; ++i) random.walls.add(Vec3(u(gen), u(gen), -0.5e-3 - 0.1 * u(gen)));
  State periodic = test::lattice(9, true, 0.4);
  for (auto& x : periodic.fluid.x) periodic.box.wrap(x);
  const int threads = omp_get_max_threads();
  for (State* s : {&random, &periodic}) {
    Neighbours nb(*s, kSkinRatio * s->d0);
    nb.build(*s);
    const auto fluid = support_rows(nb.support(), false), walls = support_rows(nb.support(), true);
    EXPECT_EQ(sorted_by_j(fluid), brute_force_support(*s, s->fluid.x, true));
    EXPECT_EQ(sorted_by_j(walls), brute_force_support(*s, s->walls.x, false));
    std::size_t pairs = 0;
    for (const auto& row : fluid) pairs += row.size();
    EXPECT_GT(pairs, 10 * s->fluid.size());
    for (int t : {1, 3}) {
      omp_set_num_threads(t);
      Neighbours other(*s, kSkinRatio * s->d0);
      other.build(*s);
      omp_set_num_threads(threads);
      EXPECT_EQ(support_rows(other.support(), false), fluid) << t << " threads";
      EXPECT_EQ(support_rows(other.support(), true), walls) << t << " threads";
    }
  }
}

TEST(SupportPairs, CompactedPairsEqualARebuildWithoutTheRemovedParticles) {
  // Removal compacts the support pairs with the lists (Neighbours::compact), over the gaps the
  // threads' regions leave. Reference: a build from the compacted positions, every row exact.
  State s = test::lattice(8, false, 0.3);
  for (int i = -4; i < 12; ++i)
    for (int j = -4; j < 12; ++j) s.walls.add(s.d0 * Vec3(i, j, -1.5));
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  std::vector<std::uint8_t> keep(s.fluid.size(), 1);
  for (std::size_t i = 1; i < keep.size(); i += 4) keep[i] = 0;
  s.fluid.compact(keep);
  nb.compact(keep);
  Neighbours fresh(s, kSkinRatio * s.d0);
  fresh.build(s);
  EXPECT_EQ(support_rows(nb.support(), false), support_rows(fresh.support(), false));
  EXPECT_EQ(support_rows(nb.support(), true), support_rows(fresh.support(), true));
  EXPECT_GT(nb.support().end(0), nb.support().begin(0));
}
