// The stopping rule of a study, `[study] until = { metric = "M", at_least = N }` with max_end_time
// (`min_pinch_offs = N` is its shorthand for metric "pinch_off_count"): a case that ends with its
// metric M below N (as its metrics.json reports it; a case that does not report M is done) is
// continued to a later scene.end_time (`jetsph run --resume --extend`) until it reaches N or
// max_end_time; then it is done, flagged statistics_incomplete. The rule is held here and read from
// here by the local scheduler, SLURM submission and execution (through case.json) and the reports.
// The next end time comes from the rate so far. For pinch_off_count, with n events after the head at
// t_1 (the head's pinch-off) and the run ended at T, r = n / (T - t_1); for any other metric, r = M/T
// (a metric that grows with the simulated time). The missing N - M need about (N - M) / r more; the
// step is 1.25 times that (a margin for the scatter), at least a tenth of T, and T itself (a
// doubling) while no rate is known; rounded up to the next observation time (metrics
// observe_interval) and capped at max_end_time. The same metrics give the same step, so a study
// resumed after a kill extends exactly as an uninterrupted one.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace jetsweep {

struct StoppingRule {
  std::string metric;      // empty: off
  double at_least = 0;
  double max_end_time = 0;
  bool active() const { return !metric.empty() && at_least > 0; }
  std::string text() const;  // "8 pinch-offs after the start-up head or t = 0.45 s", "steps >= 40 or t = 1 s"
};

// case.json's "until" object, and back (an absent or null one: off).
nlohmann::json to_json(const StoppingRule& rule);
StoppingRule stopping_rule_of(const nlohmann::json& until);

struct Extension {
  bool extend = false;      // continue to end_time
  bool incomplete = false;  // done below the rule's value: max_end_time reached
  double end_time = 0;
  std::string why;          // for plan, status and the error column
};

// metrics: the case's metrics.json of a finished run to `end_time`.
Extension next_extension(const nlohmann::json& metrics, double end_time, const StoppingRule& rule);

// The end time a case is expected to reach under the rule, from its metrics so far (the next
// extensions applied to a steady rate); `end_time` when the rule is off or already met.
double expected_end_time(const nlohmann::json& metrics, double end_time, const StoppingRule& rule);

}  // namespace jetsweep
