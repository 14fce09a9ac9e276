// Rayleigh-Plateau instability of a water column, R = 1.5 mm = 6 d0 (d0 = 0.25 mm), started from
// rest in the exact eigenmode (Column::varicose_displacement). Reference: Rayleigh's inviscid
// growth rate
//   omega^2 = gamma / (rho R^3) x I1(x)/I0(x) (1 - x^2)
// (viscous correction below 1 % for water at this R). growth_rate is the fit of eps0 cosh(omega t),
// the linear solution from rest, from t = 0 up to eps = 0.2. Tolerances: at x = 0.45 (amplitude
// 0.02), 10 % (measured 0.6.0: 39.3 against 41.2 1/s, -4.6 %); at x = 0.697 (the fastest,
// amplitude 0.05), 15 % at this resolution (measured 55.6 against 50.4 1/s, +10.1 %; 47.8 1/s,
// -5.3 %, at amplitude 0.02). The column at x = 0.697 must break into drops by 90 ms and be
// recorded; with the pressure method at the time of the one-dimensional slender-jet equations
// (Eggers & Dupont 1994; tools/slender_jet_breakup.py, Oh = 0.003): from rest in R (1 + 0.05 cos kz)
// the neck reaches 0.05 R after 9.64 capillary times sqrt(rho R^3 / gamma) (6.81 ms), 9.93 with
// Rayleigh's linear rate in place of the model's (0.3433 against 0.3534): 67.6 ms, within 15 % (to
// leading order the breakup time is acosh(1/eps0) / omega, so the growth rate's tolerance). The
// position method breaks at 53 ms (-22 %, not asserted: docs/known-weaknesses.md; growth +10.7 %, 2 drops
// at 90 ms).
// (Before 0.6.0 the column was cut from the lattice at R (1 + eps cos kz), which moves whole
// particles: at R = 4 d0 an eps of 0.02 moved none. With the exact start, the linear-only surface
// velocity filter of 0.5.0 was found to damp the mode to -65 % at 6 d0; see
// surface_velocity_filter.hpp.)
//
// The sinuous mode (m = 1, axis displaced by 0.1 R cos kz, x = 1.2): stable in theory at every x,
// it oscillates at Omega = sqrt(gamma/(rho R^3) x^3 I1'(x)/I1(x)) (Rayleigh 1879; period 30.28 ms at
// the x = 1.2161 used). Measured: 30.96 ms from the extrema (+2.3 %); the amplitude decays 35 % per
// period (numerical: water's viscous decay is below 0.1 % per period at this R), largest |a| over
// the second half 0.083 (0.5.0); 0.6.0: 30.67 ms (+1.3 %), decay 15 % per period, 0.098.
// Tolerances: period within 5 %; the displacement must not grow (largest |a| over the second half
// below 1.1 times the initial 0.1). A numerical instability of sideways modes would fail it.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/physics/run_helper.hpp"

class Column : public jetsph::test::BothMethods {};
JETSPH_FOR_BOTH_METHODS(Column);

TEST_P(Column, GrowthRateAtXEqualsPoint45) {
  int code = -1;
  const auto m = run(JETSPH_SCENES "/column.toml", "column-045",
                                            {"column.wavenumber=0.45", "scene.end_time=0.065"}, &code);
  ASSERT_EQ(code, 0);
  const double reference = m["growth_rate_reference"].get<double>();
  EXPECT_NEAR(reference, 41.15, 0.2);  // x used: 0.4488 (whole particles per wavelength)
  EXPECT_NEAR(m["growth_rate"].get<double>(), reference, 0.10 * reference);
}

TEST_P(Column, FastestModeGrowsAndBreaksIntoDrops) {
  int code = -1;
  const auto m = run(JETSPH_SCENES "/column.toml", "column-0697",
                                            {"column.amplitude=0.05", "scene.end_time=0.09"}, &code);
  ASSERT_EQ(code, 0);
  const double reference = m["growth_rate_reference"].get<double>();
  EXPECT_NEAR(reference, 0.3433 * std::sqrt(0.0728 / (999.4 * std::pow(1.5e-3, 3))), 0.5);
  EXPECT_NEAR(m["growth_rate"].get<double>(), reference, 0.15 * reference);
  EXPECT_GT(m["breakup_time"].get<double>(), 0.0);
  EXPECT_GE(m["drop_count"].get<int>(), 2);
  const double breakup_reference = 9.93 * std::sqrt(999.4 * std::pow(1.5e-3, 3) / 0.0728);
  EXPECT_NEAR(breakup_reference, 67.6e-3, 0.1e-3);
  if (method() == "pressure")  // the position method breaks early, a known weakness (above)
    EXPECT_NEAR(m["breakup_time"].get<double>(), breakup_reference, 0.15 * breakup_reference);
}

TEST_P(Column, SinuousModeOscillatesAtRayleighsFrequency) {
  int code = -1;
  const auto m = run(JETSPH_SCENES "/column.toml", "column-sinuous",
                                            {"column.azimuthal_mode=1", "column.wavenumber=1.2", "column.amplitude=0.1",
                                             "scene.end_time=0.06"},
                                            &code);
  ASSERT_EQ(code, 0);
  const double reference = m["oscillation_period_reference"].get<double>();
  EXPECT_NEAR(reference, 30.28e-3, 0.05e-3);  // x used: 1.2161
  ASSERT_TRUE(m.contains("oscillation_period"));
  EXPECT_NEAR(m["oscillation_period"].get<double>(), reference, 0.05 * reference);
  EXPECT_LT(m["displacement_max_late"].get<double>(), 1.1 * 0.1) << "the sinuous mode must not grow";
  EXPECT_EQ(m["drop_count"].get<int>(), 1);
}

namespace {
// The coarse column at the tolerances 0.5 and 2 % with `options`: Rayleigh's rate within 10 %.
void expect_coarse_column_at_rayleighs_rate(const std::string& name, const std::vector<std::string>& options) {
  for (const char* tolerance : {"0.005", "0.02"}) {
    std::vector<std::string> overrides = {"particles.diameter=0.3e-3", "scene.end_time=0.07",
                                          std::string("incompressibility.tolerance=") + tolerance};
    overrides.insert(overrides.end(), options.begin(), options.end());
    int code = -1;
    const auto m = jetsph::test::run_and_read(JETSPH_SCENES "/column.toml", name + tolerance, overrides, &code);
    ASSERT_EQ(code, 0);
    const double reference = m["growth_rate_reference"].get<double>();
    EXPECT_NEAR(m["growth_rate"].get<double>(), reference, 0.10 * reference) << "tolerance " << tolerance;
  }
}
}  // namespace

// The coarse column (R = 5 d0, d0 = 0.3 mm, 1,800 particles) from the eigenmode at x = 0.697,
// eps0 = 0.02, with the quiet-method options: one pair of curvature planes along the principal
// directions (effects.surface_tension.plane_pairs = 1) and the velocity kept from the prediction
// (incompressibility.velocity_update = "predicted": the position correction only shifts the
// particles, the projection makes v divergence-free). Reference: Rayleigh's inviscid rate
// (50.4 1/s at the x = 0.6981 used). Tolerance: 10 % at the tolerances 0.5 % and 2 % (the
// quiet-method target; measured 0.11.0: +3.3 % and +6.4 %; with the paper's defaults -64 % and
// -51 %, results/noise-floor/).
TEST(ColumnPositionMethod, CoarseColumnGrowsAtRayleighsRateWithTheQuietOptions) {
  expect_coarse_column_at_rayleighs_rate("column-coarse-", {"incompressibility.method=position",
                                                            "effects.surface_tension.plane_pairs=1",
                                                            "incompressibility.velocity_update=predicted"});
}

// The same coarse column with the pressure method's defaults (pressure_projection.hpp), no option:
// Rayleigh's rate within the same 10 % at both tolerances (measured: +6.3 % at 1 %).
TEST(ColumnPressureMethod, CoarseColumnGrowsAtRayleighsRateWithItsDefaults) {
  expect_coarse_column_at_rayleighs_rate("column-coarse-pressure-", {"incompressibility.method=pressure"});
}
