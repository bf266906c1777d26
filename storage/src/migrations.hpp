#pragma once
// Schema migrations by PRAGMA user_version: migration i takes a database from version i to i + 1.
// Append new migrations at the end; never edit one that has shipped.
#include <span>
#include <string_view>

namespace veritas::storage::sqlite {

class Connection;

/// The scripts, in order; the newest schema version is their count.
std::span<const std::string_view> migrations();
int latest_schema_version();

/// Applies the missing migrations in one transaction. Throws std::runtime_error for a database
/// made by a newer veritas (its schema is unknown here) or when a script fails (nothing applied).
void migrate(Connection& connection);

/// PRAGMA user_version of the open database.
int schema_version(Connection& connection);

}  // namespace veritas::storage::sqlite
