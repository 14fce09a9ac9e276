// Every scene key the solver knows, as text (`jetsph schema`) or as the Markdown page
// docs/scenes.md (`jetsph schema --markdown`): the common tables, then one section per scene kind
// and one per effect, each key with its type, default, what is allowed and what it means.
#pragma once
#include <string>

namespace jetsph {

std::string schema_document(bool markdown);

}  // namespace jetsph
