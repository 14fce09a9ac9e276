#include "solver/io/resume.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <map>

#include "solver/io/checkpoint.hpp"

namespace jetsph {

std::optional<Resumable> newest_valid_checkpoint(const std::string& run_folder,
                                                 const std::function<void(const std::string&)>& log) {
  const auto files = list_checkpoints(run_folder);
  for (std::size_t k = 0; k < files.size(); ++k) {
    try {
      return Resumable{read_checkpoint(files[k]), files[k]};
    } catch (const CheckpointError& e) {
      log(fmt::format("resume: {}; {}", e.what(),
                      k + 1 < files.size() ? "falling back to the previous checkpoint" : "no older checkpoint left"));
      // Set aside (kept for a post-mortem), so that it no longer sorts first nor takes a slot of
      // output.checkpoint_keep.
      std::error_code ec;
      std::filesystem::rename(files[k], files[k] + ".unusable", ec);
    }
  }
  return std::nullopt;
}

void put_scene_identity(Archive& ar, const Scene& scene) {
  ar.put_text("meta/scene_hash", scene.hash());
  ar.put_text("meta/scene", scene.resolved_text());
  ar.put_text("meta/restart_hash", scene.restart_hash(false));
  ar.put_text("meta/restart_hash_without_end_time", scene.restart_hash(true));
  ar.put_text("meta/restart_scene", scene.restart_text(false));
}


std::string scene_mismatch(const Archive& ar, const Scene& scene, bool extend) {
  if (ar.text("meta/restart_hash") == scene.restart_hash(false)) return "";
  if (extend && ar.text("meta/restart_hash_without_end_time") == scene.restart_hash(true)) return "";
  const auto was = scene_lines(ar.text("meta/restart_scene")), now = scene_lines(scene.restart_text(false));
  std::string diff;
  for (const auto& [key, value] : was) {
    if (extend && key == "scene.end_time") continue;
    const auto it = now.find(key);
    if (it == now.end()) diff += fmt::format("{} = {} in the checkpoint, absent now; ", key, value);
    else if (it->second != value) diff += fmt::format("{} = {} in the checkpoint, {} now; ", key, value, it->second);
  }
  for (const auto& [key, value] : now)
    if (!was.count(key)) diff += fmt::format("{} = {} now, absent in the checkpoint; ", key, value);
  if (diff.size() >= 2) diff.resize(diff.size() - 2);
  return diff.empty() ? "the scenes differ" : diff;
}

}  // namespace jetsph
