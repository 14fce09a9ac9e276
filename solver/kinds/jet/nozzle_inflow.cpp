#include "solver/kinds/jet/nozzle_inflow.hpp"

#include "solver/core/clusters.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace jetsph {

double Pulsation::at(double t) const {
  return mean * (1 + noise.at(t)) + amplitude * std::sin(2 * std::numbers::pi * t / period);
}

double Pulsation::integral(double t0, double t1) const {
  const double w = 2 * std::numbers::pi / period;
  return mean * (t1 - t0 + noise.integral(t0, t1)) + amplitude / w * (std::cos(w * t0) - std::cos(w * t1));
}

double profile_shape(InflowProfile profile, double r, double R) {
  if (r >= R) return 0.0;
  return profile == InflowProfile::uniform ? 1.0 : 2 * (1 - r * r / (R * R));
}

namespace {
// A column's key: its (x, y) in units of d0 / 4096, rounded (driven particles keep their column's x, y).
std::pair<std::int64_t, std::int64_t> column_key(double x, double y, double d0) {
  return {std::llround(x / d0 * 4096), std::llround(y / d0 * 4096)};
}
}  // namespace

NozzleInflow::NozzleInflow(double radius, double d0, Pulsation pulsation, double inlet_z, double domain_length,
                           double drop_removal_distance, std::vector<Eigen::Vector2d> columns,
                           InflowProfile profile, double release_z, std::vector<double> areas,
                           std::vector<double> shapes, const std::vector<double>& phases)
    : R_(radius), d0_(d0), inlet_z_(inlet_z), domain_length_(domain_length),
      drop_removal_distance_(drop_removal_distance), profile_(profile), release_z_(release_z),
      pulsation_(pulsation), columns_(std::move(columns)), shape_(std::move(shapes)), sampled_(!shape_.empty()) {
  if (!sampled_)
    for (const auto& c : columns_) shape_.push_back(profile_shape(profile_, c.norm(), R_));
  if (areas.empty()) {  // the lattice: d0^2 each, d0 apart
    double sum = 0;
    for (const double f : shape_) sum += f;
    scale_ = std::numbers::pi * R_ * R_ / (d0_ * d0_ * sum);
    spacing_.assign(columns_.size(), d0_);
  } else {
    double sum = 0;
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      sum += areas[c] * shape_[c];
      spacing_.push_back(d0_ * d0_ * d0_ / areas[c]);
    }
    scale_ = std::numbers::pi * R_ * R_ / sum;
  }
  if (sampled_)
    for (std::size_t c = 0; c < columns_.size(); ++c) column_index_[column_key(columns_[c].x(), columns_[c].y(), d0_)] = c;
  top_z_.assign(columns_.size(), inlet_z_);
  if (!phases.empty())
    for (std::size_t c = 0; c < columns_.size(); ++c) top_z_[c] -= phases[c] * spacing_[c];
}

double NozzleInflow::column_speed(std::size_t column, double t) const {
  return scale_ * pulsation_.at(t) * shape_[column];
}

double NozzleInflow::driven_shape(const Vec3& x) const {
  if (!sampled_) return profile_shape(profile_, std::hypot(x.x(), x.y()), R_);
  const auto it = column_index_.find(column_key(x.x(), x.y(), d0_));
  return it != column_index_.end() ? shape_[it->second] : profile_shape(profile_, std::hypot(x.x(), x.y()), R_);
}

void NozzleInflow::emit(State& s) {
  auto& f = s.fluid;
  // Called after predict(): the driven particles have just moved by dt u(r, t) (explicit Euler).
  // Advance the column tops the same way, and count the flux of that step.
  const double dt = s.dt, t_new = s.t + s.dt;
  if (dt > 0) {  // ubar once per step: with the noise it is a sum of 32 modes
    const double ubar = pulsation_.at(t_last_);
    for (std::size_t c = 0; c < columns_.size(); ++c) top_z_[c] -= dt * scale_ * ubar * shape_[c];
    expected_volume_ += dt * ubar * std::numbers::pi * R_ * R_;
    t_last_ = t_new;
  }
  // Free the particles that crossed the release plane; spawn where a column's top has moved a diameter down.
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.driven[i] && f.x[i].z() < release_z_) f.driven[i] = 0;
  // A column spawns once its top has moved half its spacing: it then holds round(displacement / dz)
  // particles rather than floor(...), so the injected volume has no lag of half a particle per
  // column on average (the new particle sits dz above the old top, at most dz/2 above the inlet).
  for (std::size_t c = 0; c < columns_.size(); ++c)
    while (top_z_[c] <= inlet_z_ - 0.5 * spacing_[c]) {
      top_z_[c] += spacing_[c];
      f.add(Vec3(columns_[c].x(), columns_[c].y(), top_z_[c]), Vec3::Zero(), s.next_id++);
      f.driven.back() = 1;
      f.rho.back() = s.rho0;  // until the next density sum: forces divide by it
      ++emitted_;
    }
  // The velocity of the next step, downwards.
  const double ubar_new = pulsation_.at(t_new);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.driven[i]) f.v[i] = Vec3(0, 0, -scale_ * ubar_new * driven_shape(f.x[i]));
}

// Removes, each as a whole: a detached piece (a connected set without driven particles) that has
// fallen more than drop_removal_distance below the attached column's lower end, or that reaches past
// domain_length; and the attached column's own particles past domain_length. The connected sets are
// found only when the lowest free particle is below both planes as last known: a drop crossing the
// removal plane, a column growing by that distance, or a particle past the domain end.
void NozzleInflow::remove(const State& s, const Neighbours& nb, std::vector<std::uint8_t>& keep) {
  const auto& f = s.fluid;
  double lowest = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (!f.driven[i]) lowest = std::min(lowest, f.x[i].z());
  if (!(lowest < -domain_length_ || lowest < column_bottom_ - drop_removal_distance_)) return;
  const Clusters sets = find_clusters(s, nb, kClusterLink * s.d0);
  past_.assign(f.size(), 0);  // indexed by set label (a particle index): reaches past the domain end
  attached_.assign(f.size(), 0);  // holds driven particles
  top_.assign(f.size(), -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < f.size(); ++i) {
    const std::uint32_t c = sets.label[i];
    if (f.driven[i]) attached_[c] = 1;
    else if (f.x[i].z() < -domain_length_) past_[c] = 1;
    top_[c] = std::max(top_[c], f.x[i].z());
  }
  column_bottom_ = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (attached_[sets.label[i]]) column_bottom_ = std::min(column_bottom_, f.x[i].z());
  const double removal_plane = column_bottom_ - drop_removal_distance_;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const std::uint32_t c = sets.label[i];
    if (f.driven[i]) continue;
    const bool piece_gone = !attached_[c] && (past_[c] || top_[c] < removal_plane);
    if (piece_gone || (attached_[c] && f.x[i].z() < -domain_length_)) {
      keep[i] = 0;
      ++removed_;
    }
  }
}

void NozzleInflow::save(Archive& ar, const std::string& p) const {
  ar.put_reals(p + "column_top_z", top_z_);
  ar.put_real(p + "t_last", t_last_);
  ar.put_real(p + "expected_volume", expected_volume_);
  ar.put_ints(p + "emitted_removed", {emitted_, removed_});
  ar.put_real(p + "column_bottom", column_bottom_);
}

void NozzleInflow::load(const Archive& ar, const std::string& p) {
  const auto& top = ar.reals(p + "column_top_z");
  if (top.size() != top_z_.size())
    throw CheckpointError("checkpoint entry '" + p + "column_top_z' does not fit this nozzle's cross-section");
  top_z_ = top;
  t_last_ = ar.real(p + "t_last");
  expected_volume_ = ar.real(p + "expected_volume");
  const auto& v = ar.ints(p + "emitted_removed");
  if (v.size() != 2) throw CheckpointError("checkpoint entry '" + p + "emitted_removed' has the wrong size");
  emitted_ = v[0];
  removed_ = v[1];
  column_bottom_ = ar.has(p + "column_bottom") ? ar.real(p + "column_bottom") : 0.0;
}

}  // namespace jetsph
