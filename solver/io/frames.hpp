// Particle snapshots for viewing: RUN/frames/frame_<k>.h5 (position, velocity, density, surface,
// id, and the fields the effects declare, such as laplace_pressure; single precision except id) every
// output.frame_interval simulated seconds, and RUN/frames/frames.xdmf, an XDMF 2 index that
// ParaView (File > Open, "Xdmf Reader") reads as a time series of point clouds. The nozzle and
// other wall particles are written once, to walls.h5 with walls.xdmf.
// Frames never change the physics: a frame is written at the end of the first step that reaches
// its time, the step size is not adjusted for it. The index is rewritten atomically after each
// frame; on resume, frames newer than the checkpoint are dropped from it (restore()).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "solver/effects/effect.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

class FrameWriter {
 public:
  explicit FrameWriter(const std::string& run_folder);
  void write_walls(const State& s) const;
  void write(const State& s, const std::vector<std::unique_ptr<Effect>>& effects);
  // The frames already written (from a checkpoint): their times and particle counts.
  void restore(std::vector<double> times, std::vector<std::int64_t> counts, std::vector<std::string> fields);
  const std::vector<double>& times() const { return times_; }
  const std::vector<std::int64_t>& counts() const { return counts_; }
  const std::vector<std::string>& fields() const { return fields_; }  // the effects' fields, per frame

 private:
  void write_index() const;
  std::string dir_;
  std::vector<double> times_;
  std::vector<std::int64_t> counts_;
  std::vector<std::string> fields_;
};

}  // namespace jetsph
