#pragma once
// Versioned schema migrations. The schema version is SQLite's `user_version`;
// migration i (1-based) takes a database from version i-1 to i inside one
// transaction, so a crash mid-migration leaves the previous version intact.
#include <string>
#include <vector>

#include "mapfw/storage/sqlite.hpp"

namespace mapfw::storage {

struct Migration {
  int version;
  std::string description;
  std::string sql;
};

const std::vector<Migration>& migrations();
int latest_schema_version();
int schema_version(Database& db);
// Applies the missing migrations up to `target` (default: latest). Throws if
// the file has a newer schema than this build knows (never downgrade silently).
void migrate(Database& db, int target = -1);

}  // namespace mapfw::storage
