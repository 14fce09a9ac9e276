// A case is stale when the current build resolves it differently from the run that made its result:
// another default, another method, a key the new version no longer has. Each case row keeps the
// resolved scene (Scene::resolved_text) it was last launched with; comparing it with the study's
// resolved scene of today gives the difference, key by key ("incompressibility.method: position ->
// pressure"). A key the new version adds (absent from the stored scene) makes a finished case stale
// only when it resolves to another value than the one that reproduces the versions before it
// (KeySpec::before, else its default: "added incompressibility.method = "pressure" (before the key:
// "position")"); an interrupted case resumes only from a checkpoint of the very same resolved scene
// (the solver refuses another), so for it any difference is staleness.
#pragma once
#include <string>
#include <vector>

namespace jetsweep {

struct ResolvedDifference {
  std::vector<std::string> changed;  // "key: was -> now", "key: was -> (none)" (removed)
  std::vector<std::string> added;    // "key = now": keys the stored scene does not have
  // The added keys whose value is not the one of the versions before them: "key = now (before the key: was)"
  std::vector<std::string> added_unlike_before;
};

// Both texts as resolved_text() writes them: one "key = value" line per key.
ResolvedDifference compare_resolved(const std::string& was, const std::string& now);

// Why a case in state `state` ("done", "failed", "interrupted", ...) is stale, or "" if it is not.
std::string stale_reason(const std::string& state, const std::string& was, const std::string& now);

// Whether a stale reason names `key` (for --rerun-stale-key).
bool stale_in_key(const std::string& reason, const std::string& key);

}  // namespace jetsweep
