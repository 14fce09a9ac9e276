// Cases that run until their statistics are there ([study] min_pinch_offs, max_end_time): a jet
// case that ends with fewer than min_pinch_offs pinch-offs after its start-up head (the metric
// pinch_off_count) is continued to a later scene.end_time (`jetsph run --resume --extend`), until
// it has them or has reached max_end_time; then it is done, flagged statistics_incomplete.
// The next end time comes from the events' rate so far: with n events after the head at t_1 (the
// head's pinch-off) and the run ended at T, r = n / (T - t_1), and the missing N - n need about
// (N - n) / r more; the step is 1.25 times that (a margin for the scatter of the intervals), at
// least a tenth of T, and T itself (a doubling) while no event after the head gives a rate;
// rounded up to the next observation time (metrics observe_interval) and capped at max_end_time. The same metrics give the
// same step, so a study resumed after a kill extends exactly as an uninterrupted one.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace jetsweep {

struct StatisticsRule {
  int min_pinch_offs = 0;  // 0: off
  double max_end_time = 0;
  bool active() const { return min_pinch_offs > 0; }
};

struct Extension {
  bool extend = false;      // continue to end_time
  bool incomplete = false;  // done with fewer events than asked: max_end_time reached
  double end_time = 0;
  std::string why;          // for plan, status and the error column
};

// metrics: the case's metrics.json of a finished run to `end_time`.
Extension next_extension(const nlohmann::json& metrics, double end_time, const StatisticsRule& rule);

}  // namespace jetsweep
