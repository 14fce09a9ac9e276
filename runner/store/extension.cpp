#include "runner/store/extension.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace jetsweep {

namespace {
// Up to the next observation time (q: the observe interval), so that the run ends where it would
// have observed anyway; without one, to three significant digits.
double round_up(double t, double q) {
  if (!(q > 0)) q = std::pow(10.0, std::floor(std::log10(t)) - 2);
  return std::ceil(t / q * (1 - 1e-12)) * q;
}
}  // namespace

Extension next_extension(const nlohmann::json& m, double end_time, const StatisticsRule& rule) {
  Extension e;
  if (!rule.active() || !m.contains("pinch_off_count")) return e;
  const int n = m["pinch_off_count"].get<int>(), wanted = rule.min_pinch_offs;
  if (n >= wanted) return e;
  const double T = std::max(end_time, m.value("simulated_time", end_time));
  if (T >= rule.max_end_time * (1 - 1e-9)) {
    e.incomplete = true;
    e.why = fmt::format("statistics incomplete: {} of {} pinch-offs by max_end_time = {:.4g} s", n, wanted,
                        rule.max_end_time);
    return e;
  }
  double step = T;  // no rate yet: double the run
  const auto& events = m.value("pinch_off_events", nlohmann::json::array());
  if (n > 0 && !events.empty()) {
    const double t_head = events.front()[0].get<double>();
    if (T > t_head) step = std::max(1.25 * (wanted - n) * (T - t_head) / n, 0.1 * T);
  }
  e.extend = true;
  e.end_time = std::min(rule.max_end_time, round_up(T + step, m.value("observe_interval", 0.0)));
  e.why = fmt::format("extending: {} of {} pinch-offs by t = {:.4g} s; continues to t = {:.4g} s (max_end_time {:.4g} s)",
                      n, wanted, T, e.end_time, rule.max_end_time);
  return e;
}

}  // namespace jetsweep
