#include "solver/kinds/noise_floor.hpp"

#include <algorithm>
#include <cmath>

namespace jetsph {

void SpuriousSpeed::observe(const State& s) {
  double vmax = 0, sum2 = 0;
  for (const auto& v : s.fluid.v) {
    vmax = std::max(vmax, v.norm());
    sum2 += v.squaredNorm();
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, s.fluid.size()));
  max_.push_back(vmax / scale_);
  rms_.push_back(std::sqrt(sum2 / n) / scale_);
}

double SpuriousSpeed::late_max() const {
  double worst = 0;
  for (std::size_t i = max_.size() / 2; i < max_.size(); ++i) worst = std::max(worst, max_[i]);
  return worst;
}

double SpuriousSpeed::late_rms() const {
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = rms_.size() / 2; i < rms_.size(); ++i, ++count) sum += rms_[i];
  return count ? sum / static_cast<double>(count) : 0.0;
}

void SpuriousSpeed::save(Archive& ar, const std::string& prefix) const {
  ar.put_reals(prefix + "speed_max", max_);
  ar.put_reals(prefix + "speed_rms", rms_);
}

void SpuriousSpeed::load(const Archive& ar, const std::string& prefix) {
  if (!ar.has(prefix + "speed_max")) return;  // a checkpoint of 0.10.0: the history starts at the resume
  max_ = ar.reals(prefix + "speed_max");
  rms_ = ar.reals(prefix + "speed_rms");
}

CurvatureError curvature_error(const std::vector<double>& laplace_pressure, double exact) {
  CurvatureError e;
  double sum = 0, sum2 = 0;
  for (double p : laplace_pressure) {
    if (p == 0.0) continue;
    const double d = p / exact - 1;
    sum += d;
    sum2 += d * d;
    ++e.count;
  }
  if (e.count) {
    e.mean = sum / static_cast<double>(e.count);
    e.rms = std::sqrt(sum2 / static_cast<double>(e.count));
  }
  return e;
}

}  // namespace jetsph
