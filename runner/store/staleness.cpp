#include "runner/store/staleness.hpp"

#include <fmt/format.h>

#include "solver/io/scene.hpp"
#include "solver/io/schema_document.hpp"

namespace jetsweep {

namespace {

std::string joined(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : "; ") + p;
  return out;
}

}  // namespace

ResolvedDifference compare_resolved(const std::string& was, const std::string& now) {
  const auto a = jetsph::scene_lines(was), b = jetsph::scene_lines(now);
  ResolvedDifference d;
  for (const auto& [k, v] : a) {
    const auto it = b.find(k);
    if (it == b.end()) d.changed.push_back(fmt::format("{}: {} -> (none)", k, v));
    else if (it->second != v) d.changed.push_back(fmt::format("{}: {} -> {}", k, v, it->second));
  }
  for (const auto& [k, v] : b) {
    if (a.count(k)) continue;
    d.added.push_back(fmt::format("{} = {}", k, v));
    const auto before = jetsph::value_before_key(k);
    if (before && *before != v) d.added_unlike_before.push_back(fmt::format("{} = {} (before the key: {})", k, v, *before));
  }
  return d;
}

std::string stale_reason(const std::string& state, const std::string& was, const std::string& now) {
  if (was.empty() || was == now) return "";  // never launched, or the same scene
  const ResolvedDifference d = compare_resolved(was, now);
  if (state == "interrupted") {
    std::vector<std::string> all = d.changed;
    for (const auto& a : d.added) all.push_back("added " + a);
    return all.empty() ? "" : "its checkpoint is of another resolved scene: " + joined(all);
  }
  if (state != "done" && state != "failed") return "";
  std::vector<std::string> all = d.changed;
  for (const auto& a : d.added_unlike_before) all.push_back("added " + a);
  return joined(all);
}

bool stale_in_key(const std::string& reason, const std::string& key) {
  for (std::size_t at = reason.find(key); at != std::string::npos; at = reason.find(key, at + 1)) {
    const bool starts = at == 0 || reason[at - 1] == ' ';
    const std::size_t end = at + key.size();
    const bool ends = end < reason.size() && (reason[end] == ':' || reason[end] == ' ');
    if (starts && ends) return true;
  }
  return false;
}

}  // namespace jetsweep
