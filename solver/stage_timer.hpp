// Wall seconds per named stage of the step and per built effect: the timing report that
// jetsph prints and writes as metrics "stage_seconds".
#pragma once
#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace jetsph {

class StageTimer {
 public:
  // Index of a named slot, created on first use (at set-up, never inside the step).
  std::size_t slot(const std::string& name) {
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == name) return i;
    names_.push_back(name);
    seconds_.push_back(0.0);
    return names_.size() - 1;
  }
  template <class F>
  void time(std::size_t slot, F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    seconds_[slot] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  void add(std::size_t slot, double seconds) { seconds_[slot] += seconds; }
  // For checkpoints: the seconds of every slot, in slot order.
  const std::vector<double>& seconds() const { return seconds_; }
  void restore(const std::vector<double>& seconds) {
    for (std::size_t i = 0; i < seconds_.size() && i < seconds.size(); ++i) seconds_[i] = seconds[i];
  }
  std::vector<std::pair<std::string, double>> report() const {
    std::vector<std::pair<std::string, double>> out;
    for (std::size_t i = 0; i < names_.size(); ++i) out.emplace_back(names_[i], seconds_[i]);
    return out;
  }

 private:
  std::vector<std::string> names_;
  std::vector<double> seconds_;
};

}  // namespace jetsph
