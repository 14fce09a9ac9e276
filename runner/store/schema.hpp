// The study database's schema, versioned by `PRAGMA user_version`, and its migrations.
// Versions: 1 jetsweep 0.1-0.2 (no state 'queued'); 2 up to 0.11 (no statistics columns); 3 jetsph
// 0.12.0 (the pinch-off intervals); 4 this one: each case's identity scheme (`identity`: "chosen",
// the hash of what its study chose, or "resolved", the resolved-scene hash of 0.12.0 and older, until
// the study is opened again), its provenance (version, commit, instruction set, pressure method,
// resolved scene), its staleness, and the study's generic stopping rule. Databases made before
// user_version was set (0.12.0 and older) are recognised by their tables.
// A migration runs in one transaction, after a backup copy (study.sqlite.backup-vN, VACUUM INTO);
// killed at any point it leaves the database as it was or migrated, never half. A database of a
// newer schema is refused, untouched.
#pragma once
#include <string>

namespace jetsweep {

class Database;

constexpr int kSchemaVersion = 4;

// The schema version of an open database: its user_version, or for an unversioned one the version
// its tables show; 0 for an empty database.
int schema_version_of(Database& db);

// Creates the schema of an empty database, or migrates an older one (backup first); throws
// jetsph::InputError for a newer one, before anything is written.
void open_schema(Database& db);

}  // namespace jetsweep
