// The jet's parts on synthetic particle sets, with exact references:
//  - pinch-off detection (pinch_off.hpp): a column attached to driven "nozzle" particles that
//    develops a gap is one event, at L = midpoint of the gap, volume = count x m/rho0; two drops
//    that detach while touching each other are one piece; a piece below the minimum volume is a
//    satellite; a piece that was never attached is not an event;
//  - the inflow's volume (nozzle_inflow.hpp): injected volume against integral ubar pi R^2 dt
//    within 1 %, steady and pulsating, Poiseuille and uniform; the release plane; its removal at
//    the domain end (whole detached pieces);
//  - the ring cross-section (ring_layout.hpp): its areas add up to pi R^2, its azimuthal moments
//    sum_c A_c exp(i m theta_c) vanish for m = 1, 2, 3 (exactly: a ring of n points has none below
//    m = n), where the clipped lattice's m = 4 moment does not; it is mirror-symmetric in x and y;
//    its inflow injects the volume; columns of random phases leave no layer across the nozzle;
//  - the pulsation integral against its closed form, and dominant_frequency on a sampled sine;
//  - the inflow noise (inflow_noise.hpp): unit mean square of xi over many periods (within 5 %: 32
//    modes of random frequency), no power above the cut-off f_c, its integral against the trapezoidal
//    rule of at(t), the same signal from the same seed and another from another, and the inflow's
//    injected volume following the noisy flux.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "solver/core/clusters.hpp"
#include "solver/core/splitmix.hpp"
#include "solver/kinds/jet/nozzle_inflow.hpp"
#include "solver/kinds/jet/pinch_off.hpp"
#include "solver/kinds/jet/cross_section_mean.hpp"
#include "solver/kinds/jet/ring_layout.hpp"
#include "tests/unit/lattice.hpp"
#include "solver/core/neighbours.hpp"
#include "solver/kinds/series_analysis.hpp"

using namespace jetsph;

namespace {
// A vertical line of particles at spacing d0 from z = top down to z = bottom (exclusive of gaps).
void add_line(State& s, double top, int count, bool driven) {
  for (int k = 0; k < count; ++k) {
    s.fluid.add(Vec3(0, 0, top - k * s.d0), Vec3::Zero(), s.next_id++);
    s.fluid.driven.back() = driven;
  }
}

Clusters sets_of(State& s) {
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  return find_clusters(s, nb, kClusterLink * s.d0);
}

// The columns of the square lattice of spacing d0 inside r < R, as the jet builds them.
std::vector<Eigen::Vector2d> lattice_columns(double R, double d0) {
  std::vector<Eigen::Vector2d> columns;
  const int reach = static_cast<int>(std::ceil(R / d0)) + 1;
  for (int j = -reach; j < reach; ++j)
    for (int i = -reach; i < reach; ++i) {
      const Eigen::Vector2d c((i + 0.5) * d0, (j + 0.5) * d0);
      if (c.norm() < R) columns.push_back(c);
    }
  return columns;
}

// 2000 steps of dt = 50 us of the driven liquid and the inflow, as Solver::step orders them.
void run_inflow(State& s, NozzleInflow& inflow) {
  const double dt = 50e-6;
  for (int step = 0; step < 2000; ++step) {
    for (std::size_t i = 0; i < s.fluid.size(); ++i) s.fluid.x[i] += dt * s.fluid.v[i];  // predict()
    s.dt = dt;
    inflow.emit(s);
    s.t += dt;
  }
}
}  // namespace

TEST(PinchOff, ColumnThatDevelopsAGapIsOneEvent) {
  State s = test::empty_state();
  const double d0 = s.d0;
  add_line(s, 3.5 * d0, 4, true);    // nozzle: z = 3.5 .. 0.5 d0
  add_line(s, -0.5 * d0, 30, false);  // jet: z = -0.5 .. -29.5 d0
  PinchOffObserver observer(0.0);
  auto sets = sets_of(s);
  EXPECT_NEAR(observer.observe(s, sets), 29.5 * d0, 1e-12);  // H: the lowest attached particle
  EXPECT_TRUE(observer.events().empty());
  // Open a gap between z = -10.5 d0 and z = -13.5 d0: move the lower 17 particles down by 2 d0.
  for (std::size_t i = 0; i < s.fluid.size(); ++i)
    if (s.fluid.x[i].z() < -12 * d0) s.fluid.x[i].z() -= 2 * d0;
  s.t = 0.01;
  sets = sets_of(s);
  const double H = observer.observe(s, sets);
  EXPECT_NEAR(H, 11.5 * d0, 1e-12);
  ASSERT_EQ(observer.events().size(), 1u);
  const auto& e = observer.events().front();
  EXPECT_NEAR(e.t, 0.01, 1e-15);
  EXPECT_NEAR(e.length, 0.5 * (11.5 + 14.5) * d0, 1e-12);  // midpoint of the break
  EXPECT_NEAR(e.volume, 18 * s.m / s.rho0, 1e-18);
  // The piece falls on: it is no new event.
  for (std::size_t i = 0; i < s.fluid.size(); ++i)
    if (s.fluid.x[i].z() < -13 * d0) s.fluid.x[i].z() -= 5 * d0;
  sets = sets_of(s);
  observer.observe(s, sets);
  EXPECT_EQ(observer.events().size(), 1u);
}

TEST(PinchOff, TouchingDropsAreOnePieceAndSmallOnesAreSatellites) {
  State s = test::empty_state();
  const double d0 = s.d0;
  add_line(s, 1.5 * d0, 2, true);
  add_line(s, -0.5 * d0, 20, false);
  PinchOffObserver observer(10.5 * s.m / s.rho0);  // pieces of fewer than 11 particles are satellites
  auto sets = sets_of(s);
  observer.observe(s, sets);
  // Detach the lower 12 particles as two touching "drops" (one connected piece), and a 5-particle
  // satellite between them and the column.
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    const double z = s.fluid.x[i].z();
    if (z < -8 * d0) s.fluid.x[i].z() -= 6 * d0;        // 12 particles
    else if (z < -2.8 * d0) s.fluid.x[i].z() -= 2 * d0;  // 5 particles
  }
  sets = sets_of(s);
  observer.observe(s, sets);
  ASSERT_EQ(observer.events().size(), 1u);
  EXPECT_NEAR(observer.events().front().volume, 12 * s.m / s.rho0, 1e-18);
  EXPECT_EQ(observer.satellites(), 1u);
}

TEST(PinchOff, APieceThatWasNeverAttachedIsNoEvent) {
  State s = test::empty_state();
  add_line(s, 0.5 * s.d0, 2, true);
  add_line(s, -20 * s.d0, 10, false);  // a drop far below, never attached
  PinchOffObserver observer(0.0);
  auto sets = sets_of(s);
  observer.observe(s, sets);
  observer.observe(s, sets);
  EXPECT_TRUE(observer.events().empty());
}

TEST(Pulsation, IntegralMatchesTheClosedForm) {
  const Pulsation p{0.39, 0.1, 0.05};
  // integral_0^T/4 ubar dt = U T/4 + A T / (2 pi)
  EXPECT_NEAR(p.integral(0, 0.0125), 0.39 * 0.0125 + 0.1 * 0.05 / (2 * std::numbers::pi), 1e-15);
  EXPECT_NEAR(p.at(0.0125), 0.49, 1e-15);
}

TEST(InflowNoise, HasTheRequestedMeanSquareBelowTheCutoffAndItsExactIntegral) {
  const double eps = 0.01, fc = 40.0, T = 20.0, dt = 1e-4;
  const InflowNoise a(eps, fc, 7), b(eps, fc, 7), c(eps, fc, 8);
  double square = 0, trapezoid = 0;
  const int n = static_cast<int>(T / dt);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    square += a.at(t) * a.at(t) / n;
    trapezoid += 0.5 * dt * (a.at(t) + a.at(t + dt));
  }
  // Over T = 800 / f_c the cross terms of the 32 modes average out: mean square eps^2 within 5 %.
  EXPECT_NEAR(square / (eps * eps), 1.0, 0.05);
  // Trapezoidal rule error dt^2 T max|xi''| / 12 <= 1e-8 T (2 pi f_c)^2 eps sqrt(64) / 12, far below 1e-6.
  EXPECT_NEAR(a.integral(0, T), trapezoid, 1e-6);
  EXPECT_EQ(a.at(1.2345), b.at(1.2345)) << "the same seed gives the same signal";
  EXPECT_NE(a.at(1.2345), c.at(1.2345)) << "another seed another";
  // No mode above f_c: sampled at 4 f_c, the periodogram above f_c holds no more than leakage.
  const double ds = 1 / (4 * fc);
  std::vector<double> xs;
  for (double t = 0; t < T; t += ds) xs.push_back(a.at(t));
  double below = 0, above = 0;
  for (double f = 1.0; f < 2 * fc; f += 0.5) {
    double re = 0, im = 0;
    for (std::size_t k = 0; k < xs.size(); ++k) {
      re += xs[k] * std::cos(2 * std::numbers::pi * f * k * ds);
      im += xs[k] * std::sin(2 * std::numbers::pi * f * k * ds);
    }
    (f <= fc ? below : above) += re * re + im * im;
  }
  EXPECT_LT(above, 0.01 * below);
  EXPECT_LE(std::abs(a.at(3.0)), a.bound());
  EXPECT_EQ(InflowNoise().at(1.0), 0.0);
}

TEST(NozzleInflow, InjectsTheVolumeOfTheMeanVelocity) {
  // A 3 mm nozzle at d0 = 0.2 mm; columns as the jet builds them. Steady 0.38 m/s and pulsating
  // 0.39 + 0.1 sin(2 pi t / 0.05) for 0.1 s with dt = 50 us: injected volume (particles x m/rho0)
  // against integral ubar pi R^2 dt within 1 % (reference: the integral in closed form).
  // With the inflow noise (eps = 0.05, f_c = 40 Hz) the same against the noisy ubar's integral.
  Pulsation noisy{0.38, 0.0, 0.05};
  noisy.noise = InflowNoise(0.05, 40.0, 3);
  for (const Pulsation& p : {Pulsation{0.38, 0.0, 0.05}, Pulsation{0.39, 0.1, 0.05}, noisy}) {
    State s = test::empty_state(0.2e-3);
    const double R = 1.5e-3, d0 = s.d0;
    NozzleInflow inflow(R, d0, p, 19.5 * d0, 0.1, 0.1, lattice_columns(R, d0));
    run_inflow(s, inflow);
    const double expected = p.integral(0, s.t) * std::numbers::pi * R * R;
    EXPECT_NEAR(inflow.injected_volume(s) / expected, 1.0, 0.01) << "amplitude " << p.amplitude;
    EXPECT_NEAR(inflow.expected_volume() / expected, 1.0, 1e-3) << "the left Riemann sum of the steps";
  }
}

TEST(NozzleInflow, RemovesDetachedPiecesWholeAndCutsTheAttachedColumnAtTheDomainEnd) {
  // domain_length 20 d0 below the exit. An attached column (driven nozzle particles above z = 0)
  // reaching down to -24.5 d0 loses only its particles below -20 d0 (5); a detached 10-particle
  // line from -15.5 to -24.5 d0, beside it, goes as a whole (10); a detached line entirely above the
  // plane stays. Reference: the counts, exact.
  State s = test::empty_state();
  const double d0 = s.d0;
  add_line(s, 3.5 * d0, 4, true);     // nozzle
  add_line(s, -0.5 * d0, 25, false);  // attached: -0.5 .. -24.5 d0
  for (int k = 0; k < 10; ++k) s.fluid.add(Vec3(10 * d0, 0, -(15.5 + k) * d0), Vec3::Zero(), s.next_id++);
  for (int k = 0; k < 5; ++k) s.fluid.add(Vec3(-10 * d0, 0, -(5.5 + k) * d0), Vec3::Zero(), s.next_id++);
  const std::size_t before = s.fluid.size();
  NozzleInflow inflow(1.5e-3, d0, Pulsation{0.38, 0.0, 0.05}, 3.5 * d0, 20 * d0, 100 * d0, {});
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  std::vector<std::uint8_t> keep(s.fluid.size(), 1);
  inflow.remove(s, nb, keep);
  s.fluid.compact(keep);
  EXPECT_EQ(inflow.removed(), 15);
  EXPECT_EQ(s.fluid.size(), before - 15);
  double lowest_attached = 0;
  int beside = 0;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    if (s.fluid.x[i].x() == 0) lowest_attached = std::min(lowest_attached, s.fluid.x[i].z());
    if (s.fluid.x[i].x() > 5 * d0) ++beside;
  }
  EXPECT_NEAR(lowest_attached, -19.5 * d0, 1e-12);
  EXPECT_EQ(beside, 0);
}

TEST(NozzleInflow, RemovesADetachedPieceOnceItIsTheRemovalDistanceBelowTheColumnsEnd) {
  // drop_removal_distance 10 d0, domain 100 d0. The attached column ends at -9.5 d0; a detached
  // line with its top 5 d0 below that end stays, one with its top 15 d0 below goes as a whole (6),
  // and nothing of the column goes. Reference: the counts, exact.
  State s = test::empty_state();
  const double d0 = s.d0;
  add_line(s, 3.5 * d0, 4, true);     // nozzle
  add_line(s, -0.5 * d0, 10, false);  // attached: -0.5 .. -9.5 d0
  for (int k = 0; k < 6; ++k) s.fluid.add(Vec3(0, 0, -(14.5 + k) * d0), Vec3::Zero(), s.next_id++);  // top -14.5
  for (int k = 0; k < 6; ++k) s.fluid.add(Vec3(0, 0, -(24.5 + k) * d0), Vec3::Zero(), s.next_id++);  // top -24.5
  NozzleInflow inflow(1.5e-3, d0, Pulsation{0.38, 0.0, 0.05}, 3.5 * d0, 100 * d0, 10 * d0, {});
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  std::vector<std::uint8_t> keep(s.fluid.size(), 1);
  inflow.remove(s, nb, keep);
  EXPECT_EQ(inflow.removed(), 6);
  for (std::size_t i = 0; i < s.fluid.size(); ++i)
    EXPECT_EQ(keep[i], s.fluid.x[i].z() < -20 * d0 ? 0 : 1) << "z = " << s.fluid.x[i].z() / d0 << " d0";
}

TEST(SeriesAnalysis, DominantFrequencyOfASampledSine) {
  // H(t) = 20 mm + 5 mm sin(2 pi 20 t) + a 3 Hz wobble + a linear growth of 40 mm/s, sampled every
  // 1 ms for 0.5 s: 20 Hz within 1 %.
  std::vector<double> t, y;
  for (int k = 0; k <= 500; ++k) {
    t.push_back(1e-3 * k);
    y.push_back(0.02 + 0.04 * t.back() + 0.005 * std::sin(2 * std::numbers::pi * 20 * t.back()) +
                0.001 * std::sin(2 * std::numbers::pi * 3 * t.back()));
  }
  EXPECT_NEAR(dominant_frequency(t, y), 20.0, 0.2);
}

TEST(NozzleInflow, UniformProfileCarriesTheSameFluxAndTheReleasePlaneFreesTheLiquid) {
  // jet.inflow_profile = "uniform": every column at the same speed, the discrete flux exactly
  // ubar pi R^2 (speed * columns * d0^2, to rounding), the injected volume within 1 % as above;
  // jet.release_depth: a driven particle becomes free once below z = release_z, not before.
  State s = test::empty_state(0.2e-3);
  const double R = 1.5e-3, d0 = s.d0, release = 3 * d0;
  const std::vector<Eigen::Vector2d> columns = lattice_columns(R, d0);
  const Pulsation p{0.38, 0.0, 0.05};
  NozzleInflow inflow(R, d0, p, 19.5 * d0, 0.1, 0.1, columns, InflowProfile::uniform, release);
  EXPECT_DOUBLE_EQ(inflow.column_speed(0, 0.0), inflow.column_speed(columns.size() / 2, 0.0));
  EXPECT_NEAR(inflow.column_speed(0, 0.0) * static_cast<double>(columns.size()) * d0 * d0,
              0.38 * std::numbers::pi * R * R, 1e-12);
  run_inflow(s, inflow);
  const double dt = 50e-6;
  EXPECT_NEAR(inflow.injected_volume(s) / (p.integral(0, s.t) * std::numbers::pi * R * R), 1.0, 0.01);
  std::size_t free_above = 0, driven_below = 0, released = 0;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    free_above += !s.fluid.driven[i] && s.fluid.x[i].z() > release + dt * 0.76;  // freed this step at most
    driven_below += s.fluid.driven[i] && s.fluid.x[i].z() < release;
    released += !s.fluid.driven[i];
  }
  EXPECT_EQ(free_above, 0u);
  EXPECT_EQ(driven_below, 0u);
  EXPECT_GT(released, 100u);
}

namespace {
// |sum_c A_c exp(i m theta_c)| / sum_c A_c: the share of the azimuthal mode m in the cross-section.
double azimuthal_moment(const std::vector<Eigen::Vector2d>& points, const std::vector<double>& areas, int m) {
  double re = 0, im = 0, total = 0;
  for (std::size_t c = 0; c < points.size(); ++c) {
    const double theta = std::atan2(points[c].y(), points[c].x());
    re += areas[c] * std::cos(m * theta);
    im += areas[c] * std::sin(m * theta);
    total += areas[c];
  }
  return std::hypot(re, im) / total;
}
}  // namespace

TEST(RingLayout, CoversTheDiscWithoutLowAzimuthalModes) {
  // Radii the studies use (3.75 and 5 d0) and others; reference: pi R^2, and the discrete Fourier
  // sums of equally spaced points (zero for every m that no ring's point count divides).
  for (const double radii : {2.2, 3.75, 5.0, 6.4, 7.5}) {
    const double d0 = 1e-4, R = radii * d0;
    const RingLayout rings = disc_rings(R, d0);
    double area = 0, closest = 1e9;
    for (std::size_t c = 0; c < rings.points.size(); ++c) {
      area += rings.areas[c];
      EXPECT_LT(rings.points[c].norm(), R);
      for (std::size_t e = 0; e < c; ++e) closest = std::min(closest, (rings.points[c] - rings.points[e]).norm());
    }
    EXPECT_NEAR(area / (std::numbers::pi * R * R), 1.0, 1e-12) << radii;
    EXPECT_GT(closest, 0.8 * d0) << radii << ": no two columns closer than 0.8 d0";
    for (int m : {1, 2, 3}) EXPECT_LT(azimuthal_moment(rings.points, rings.areas, m), 1e-12) << radii << " m " << m;
    for (const auto& p : rings.points) {  // the mirror images of every column are columns too
      auto has = [&](const Eigen::Vector2d& q) {
        return std::any_of(rings.points.begin(), rings.points.end(), [&](const auto& o) { return (o - q).norm() < 1e-9 * d0; });
      };
      EXPECT_TRUE(has({-p.x(), p.y()}) && has({p.x(), -p.y()})) << radii;
    }
    std::vector<Eigen::Vector2d> lattice;
    for (int j = -10; j < 10; ++j)
      for (int i = -10; i < 10; ++i)
        if (Eigen::Vector2d c((i + 0.5) * d0, (j + 0.5) * d0); c.norm() < R) lattice.push_back(c);
    const std::vector<double> square(lattice.size(), d0 * d0);
    EXPECT_LT(azimuthal_moment(lattice, square, 1), 1e-12) << "the lattice is symmetric under a half turn";
    EXPECT_GT(azimuthal_moment(lattice, square, 4), 1e-3) << radii << ": the clipped lattice forces m = 4";
    for (const auto& w : annulus_rings(R, d0, 3)) {
      EXPECT_GT(w.norm(), R);
      EXPECT_LT(w.norm(), R + 3 * d0);
    }
  }
}

TEST(NozzleInflow, RingsInjectTheVolumeOfTheMeanVelocity) {
  // The rings of a 3 mm nozzle at d0 = 0.2 mm, Poiseuille and uniform, steady 0.38 m/s for 0.1 s:
  // the discrete flux sum_c u_c A_c is ubar pi R^2 to rounding and the injected volume within 1 %
  // (reference: the integral in closed form), each column's particles d0^3 / A_c apart.
  for (const InflowProfile profile : {InflowProfile::poiseuille, InflowProfile::uniform}) {
    State s = test::empty_state(0.2e-3);
    const double R = 1.5e-3, d0 = s.d0;
    const RingLayout rings = disc_rings(R, d0);
    const Pulsation p{0.38, 0.0, 0.05};
    NozzleInflow inflow(R, d0, p, 19.5 * d0, 0.1, 0.1, rings.points, profile, 0.0, rings.areas);
    double flux = 0;
    for (std::size_t c = 0; c < rings.points.size(); ++c) {
      flux += inflow.column_speed(c, 0.0) * rings.areas[c];
      EXPECT_NEAR(inflow.spacing(c) * rings.areas[c], d0 * d0 * d0, 1e-24);
    }
    EXPECT_NEAR(flux / (0.38 * std::numbers::pi * R * R), 1.0, 1e-12);
    run_inflow(s, inflow);
    EXPECT_NEAR(inflow.injected_volume(s) / (p.integral(0, s.t) * std::numbers::pi * R * R), 1.0, 0.01);
  }
}

TEST(NozzleInflow, RandomPhasesLeaveNoLayerAcrossTheNozzleAndInjectTheVolume) {
  // The lattice's columns of a 3 mm nozzle at d0 = 0.2 mm, the plug inflow (every column at the same
  // speed: aligned, they would spawn in the same step and stay in layers), 0.38 m/s for 0.1 s, each
  // column's top started phi_c d0 below the inlet, phi_c uniform in [-1/2, 1/2) from a seed.
  // References: the injected volume within 1 % of the closed-form integral; every column's particles
  // exactly d0 apart; the heights z mod d0 of the driven particles in ten bins, none holding more
  // than twice its share (aligned: one bin holds them all, checked as the control); and no step in
  // which more than a quarter of the columns spawn (aligned: all of them).
  const double R = 1.5e-3, d0 = 0.2e-3;
  const std::vector<Eigen::Vector2d> columns = lattice_columns(R, d0);
  SplitMix random(5);
  std::vector<double> phases;
  for (std::size_t c = 0; c < columns.size(); ++c) phases.push_back(0.5 * random.uniform());
  const Pulsation p{0.38, 0.0, 0.05};
  for (const bool aligned : {false, true}) {
    State s = test::empty_state(d0);
    const double inlet = 19.5 * d0;
    NozzleInflow inflow(R, d0, p, inlet, 0.1, 0.1, columns, InflowProfile::uniform, 0.0, {}, {},
                        aligned ? std::vector<double>{} : phases);
    std::size_t most = 0;  // the most columns that spawned in one step
    const double dt = 50e-6;
    for (int step = 0; step < 2000; ++step) {
      for (std::size_t i = 0; i < s.fluid.size(); ++i) s.fluid.x[i] += dt * s.fluid.v[i];
      const std::int64_t before = inflow.emitted();
      s.dt = dt;
      inflow.emit(s);
      s.t += dt;
      if (step > 0) most = std::max(most, static_cast<std::size_t>(inflow.emitted() - before));
    }
    EXPECT_NEAR(inflow.injected_volume(s) / (p.integral(0, s.t) * std::numbers::pi * R * R), 1.0, 0.01);
    std::vector<int> bins(10, 0);
    std::map<std::pair<long, long>, std::vector<double>> heights;  // of each column's particles
    int driven = 0;
    for (std::size_t i = 0; i < s.fluid.size(); ++i) {
      const double z = s.fluid.x[i].z();
      if (z < inlet - 40 * d0) continue;  // the nozzle's length of the columns
      ++driven;
      const double phase = z / d0 - std::floor(z / d0);
      ++bins[std::min(9, static_cast<int>(10 * phase))];
      heights[{std::lround(s.fluid.x[i].x() / d0 * 16), std::lround(s.fluid.x[i].y() / d0 * 16)}].push_back(z);
    }
    for (auto& [key, z] : heights) {
      std::sort(z.begin(), z.end());
      for (std::size_t k = 1; k < z.size(); ++k) EXPECT_NEAR(z[k] - z[k - 1], d0, 1e-12 * d0);
    }
    const int fullest = *std::max_element(bins.begin(), bins.end());
    if (aligned) {
      EXPECT_EQ(fullest, driven) << "the control: aligned columns are layers";
      EXPECT_EQ(most, columns.size());
    } else {
      EXPECT_LT(fullest, 2 * driven / 10);
      EXPECT_LT(most, columns.size() / 4);
    }
  }
}

TEST(CrossSectionMean, PoiseuilleMeansOverCellsAndAnnuliMatchTheirClosedForms) {
  // f = 2 (1 - r^2/R^2). Over a square cell of side d0 wholly inside the nozzle its mean is
  // 2 (1 - (r_c^2 + d0^2/6) / R^2) (the cell's second moment d0^2/12 per axis); over the annulus
  // r1 <= r < r2 it is 2 (1 - (r1^2 + r2^2) / (2 R^2)); the annuli of the ring layout times their
  // means add up to the profile's integral over the disc, pi R^2 (ubar = 1). Tolerances: the midpoint
  // rules' errors, on a cell 4 (d0 / R)^2 / (12 n^2) = 3.3e-6 (n = 64 per axis), on an annulus below 1e-5.
  const double d0 = 1e-4, R = 5 * d0;
  const auto f = [R](double r) { return profile_shape(InflowProfile::poiseuille, r, R); };
  for (const Eigen::Vector2d c : {Eigen::Vector2d(0.5 * d0, 0.5 * d0), Eigen::Vector2d(2.5 * d0, 1.5 * d0),
                                  Eigen::Vector2d(-3.5 * d0, 0.5 * d0)})
    EXPECT_NEAR(cell_mean(f, c, d0, R), 2 * (1 - (c.squaredNorm() + d0 * d0 / 6) / (R * R)), 4e-6);
  EXPECT_NEAR(annulus_mean(f, 2 * d0, 3 * d0), 2 * (1 - (4.0 + 9.0) / (2 * 25.0)), 1e-5);
  const RingLayout rings = disc_rings(R, d0);
  double flux = 0;
  for (std::size_t c = 0; c < rings.points.size(); ++c)
    flux += rings.areas[c] * annulus_mean(f, rings.bands[c].x(), rings.bands[c].y());
  EXPECT_NEAR(flux / (std::numbers::pi * R * R), 1.0, 1e-5);
  // A lattice column whose cell the wall cuts: (3.5, 3.5) d0 at R = 5 d0 has f = 0.04 at its centre;
  // the part of its cell inside the nozzle (55 %) reaches in to r = 4.24 d0, where f = 0.56: its mean
  // lies between, at 0.196 (the same mean on a 1024^2 grid).
  EXPECT_NEAR(cell_mean(f, Eigen::Vector2d(3.5 * d0, 3.5 * d0), d0, R), 0.196, 0.002);
}
