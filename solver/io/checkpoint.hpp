// Restartable checkpoints: an Archive (archive.hpp) as one HDF5 file, one dataset per key, in
// RUN/checkpoints/step_<step>.h5.
// Crash safety: the file is written under a temporary name in the same folder, marked complete
// (root attributes `complete` = 1 and `checksum`, FNV-1a 64 over every key and its bytes), flushed,
// fsync'ed and renamed; the folder is fsync'ed too. A kill at any moment leaves either the old set
// of checkpoints or the old set plus a complete new one; stray temporary files are ignored and
// removed by the next write. read_checkpoint() verifies the mark and the checksum.
// Test hook: JETSPH_FAULT=kill-in-checkpoint:K raises SIGKILL half-way through the K-th write of
// the process (datasets written, not yet marked complete), as a `kill -9` there would.
#pragma once
#include <string>
#include <vector>

#include "solver/io/archive.hpp"

namespace jetsph {

std::string checkpoint_folder(const std::string& run_folder);

// Writes RUN/checkpoints/step_<step>.h5 atomically and keeps the newest `keep`; returns its path.
std::string write_checkpoint(const std::string& run_folder, std::int64_t step, const Archive& archive, int keep);

// Reads and verifies one checkpoint file; throws CheckpointError saying what is wrong.
Archive read_checkpoint(const std::string& path);

// Checkpoint files of a run folder, newest (highest step) first.
std::vector<std::string> list_checkpoints(const std::string& run_folder);

}  // namespace jetsph
