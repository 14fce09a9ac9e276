// Choosing the checkpoint a `jetsph run --resume` continues from: the newest one in RUN/checkpoints
// that reads back complete and with a matching checksum; an unusable newer one is skipped with a
// log line saying why (a truncated file, a write that was killed). The checkpoint must come from
// the same scene: its restart hash (Scene::restart_hash) must match, so a resume is refused when
// any key that changes the physics differs; `--extend` also allows scene.end_time to differ.
#pragma once
#include <functional>
#include <optional>
#include <string>

#include "solver/io/archive.hpp"
#include "solver/io/scene.hpp"

namespace jetsph {

struct Resumable {
  Archive archive;
  std::string path;
};

// The newest valid checkpoint of the run folder, or none; `log` receives the fallbacks.
std::optional<Resumable> newest_valid_checkpoint(const std::string& run_folder,
                                                 const std::function<void(const std::string&)>& log);

// The checkpoint's scene identity, written by the run (meta/*).
void put_scene_identity(Archive& ar, const Scene& scene);

// "" if the checkpoint may continue under this scene, else what differs (the keys and values).
std::string scene_mismatch(const Archive& ar, const Scene& scene, bool extend);

}  // namespace jetsph
