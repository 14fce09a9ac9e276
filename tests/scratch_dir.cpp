// Linked into every test executable: its scratch folders, and those of the processes it starts,
// go under this build tree (std::filesystem::temp_directory_path reads TMPDIR), so that two
// builds or two clones never share them.
#include <cstdlib>

namespace {
const int kScratchDir = (setenv("TMPDIR", JETSPH_TEST_TMP, 1), 0);
}  // namespace
