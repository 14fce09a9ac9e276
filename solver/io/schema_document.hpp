// Every scene key the solver knows, as text (`jetsph schema`) or as the Markdown page
// docs/scenes.md (`jetsph schema --markdown`): the common tables, then one section per scene kind
// and one per effect, each key with its type, default, what is allowed and what it means.
#pragma once
#include <optional>
#include <string>

namespace jetsph {

std::string schema_document(bool markdown);

// The value, as resolved_text() writes it, that reproduces the versions before `key` existed: the
// key's declared `before`, else its default; none for a key this build does not know.
std::optional<std::string> value_before_key(const std::string& key);

}  // namespace jetsph
