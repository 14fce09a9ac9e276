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

// The metric's rate per simulated second after its start (0: none known yet).
double rate_of(const nlohmann::json& m, const std::string& metric, double value, double T, double& start) {
  start = 0;
  if (metric == "pinch_off_count") {
    const auto& events = m.value("pinch_off_events", nlohmann::json::array());
    if (value <= 0 || events.empty()) return 0;
    start = events.front()[0].get<double>();  // the head's pinch-off: the events counted follow it
    return T > start ? value / (T - start) : 0;
  }
  return value > 0 && T > 0 ? value / T : 0;
}

// "0 of 2 pinch-offs", "drop_count = 4 of 10".
std::string progress(const std::string& metric, double value, double wanted) {
  if (metric == "pinch_off_count") return fmt::format("{:g} of {:g} pinch-offs", value, wanted);
  return fmt::format("{} = {:g} of {:g}", metric, value, wanted);
}
}  // namespace

std::string StoppingRule::text() const {
  if (metric == "pinch_off_count")
    return fmt::format("{:g} pinch-offs after the start-up head or t = {:.4g} s", at_least, max_end_time);
  return fmt::format("{} >= {:g} or t = {:.4g} s", metric, at_least, max_end_time);
}

nlohmann::json to_json(const StoppingRule& rule) {
  if (!rule.active()) return nullptr;
  return {{"metric", rule.metric}, {"at_least", rule.at_least}, {"max_end_time", rule.max_end_time}};
}

StoppingRule stopping_rule_of(const nlohmann::json& until) {
  if (!until.is_object()) return {};
  return {until.value("metric", std::string()), until.value("at_least", 0.0), until.value("max_end_time", 0.0)};
}

Extension next_extension(const nlohmann::json& m, double end_time, const StoppingRule& rule) {
  Extension e;
  if (!rule.active() || !m.contains(rule.metric) || !m[rule.metric].is_number()) return e;
  const double value = m[rule.metric].get<double>(), wanted = rule.at_least;
  if (value >= wanted) return e;
  const double T = std::max(end_time, m.value("simulated_time", end_time));
  if (T >= rule.max_end_time * (1 - 1e-9)) {
    e.incomplete = true;
    e.why = fmt::format("statistics incomplete: {} by max_end_time = {:.4g} s", progress(rule.metric, value, wanted),
                        rule.max_end_time);
    return e;
  }
  double start = 0;
  const double r = rate_of(m, rule.metric, value, T, start);
  const double step = r > 0 ? std::max(1.25 * (wanted - value) / r, 0.1 * T) : T;  // no rate yet: double the run
  e.extend = true;
  e.end_time = std::min(rule.max_end_time, round_up(T + step, m.value("observe_interval", 0.0)));
  e.why = fmt::format("extending: {} by t = {:.4g} s; continues to t = {:.4g} s (max_end_time {:.4g} s)",
                      progress(rule.metric, value, wanted), T, e.end_time, rule.max_end_time);
  return e;
}

double expected_end_time(const nlohmann::json& m, double end_time, const StoppingRule& rule) {
  if (!rule.active() || !m.contains(rule.metric) || !m[rule.metric].is_number()) return end_time;
  const double value = m[rule.metric].get<double>();
  const double T = m.value("simulated_time", end_time);  // when the metric had this value
  if (value >= rule.at_least) return end_time;
  double start = 0;
  const double r = rate_of(m, rule.metric, value, T, start);
  const double end = r > 0 ? T + (rule.at_least - value) / r : 2 * T;
  return std::max(end_time, std::min(rule.max_end_time, end));
}

}  // namespace jetsweep
