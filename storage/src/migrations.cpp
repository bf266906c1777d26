#include "migrations.hpp"

#include <array>
#include <stdexcept>
#include <string>

#include "sqlite_connection.hpp"

namespace veritas::storage::sqlite {
namespace {

// Version 1: the whole store. Statuses are stored by name so that an operator reading the file
// with the sqlite3 shell sees what the API says. Jobs, assets and idempotency rows name their
// tenant without a foreign key: tenants come from API keys, and retiring a key must never take
// results with it. Everything a job produced cascades from the job, so delete_job is one DELETE.
constexpr std::string_view kVersion1 = R"sql(
CREATE TABLE tenants (
  id         TEXT PRIMARY KEY,
  name       TEXT NOT NULL,
  created_ms INTEGER NOT NULL
);

CREATE TABLE api_keys (
  key_hash   TEXT PRIMARY KEY,            -- hex SHA-256 of the secret; never the secret
  tenant_id  TEXT NOT NULL REFERENCES tenants(id) ON DELETE CASCADE,
  name       TEXT NOT NULL,
  admin      INTEGER NOT NULL DEFAULT 0,
  created_ms INTEGER NOT NULL
);
CREATE INDEX api_keys_by_tenant ON api_keys(tenant_id);

CREATE TABLE jobs (
  seq              INTEGER PRIMARY KEY AUTOINCREMENT,  -- queue order and list cursor, never reused
  id               TEXT NOT NULL UNIQUE,
  tenant_id        TEXT NOT NULL,
  name             TEXT NOT NULL,
  status           TEXT NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  spec_json        TEXT NOT NULL,
  summary_json     TEXT NOT NULL DEFAULT '',
  error            TEXT NOT NULL DEFAULT '',
  test_hook        TEXT NOT NULL DEFAULT '',
  runs_total       INTEGER NOT NULL,
  runs_done        INTEGER NOT NULL DEFAULT 0,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  created_ms       INTEGER NOT NULL,
  started_ms       INTEGER,
  finished_ms      INTEGER
);
CREATE INDEX jobs_by_status ON jobs(status, seq);        -- the claim, the queue limit, counts
CREATE INDEX jobs_by_tenant ON jobs(tenant_id, seq);     -- a tenant's listing, newest first

CREATE TABLE job_assets (
  job_id   TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  asset_id TEXT NOT NULL,
  PRIMARY KEY (job_id, asset_id)
);
CREATE INDEX job_assets_by_asset ON job_assets(asset_id);

CREATE TABLE runs (
  job_id           TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  run              INTEGER NOT NULL,
  user_index       INTEGER NOT NULL,
  repetition       INTEGER NOT NULL,
  user_model       TEXT NOT NULL,
  status           TEXT NOT NULL CHECK (status IN ('queued', 'running', 'finished', 'failed', 'cancelled')),
  outcome          TEXT NOT NULL DEFAULT '',
  duration_s       REAL NOT NULL DEFAULT 0,
  failure_json     TEXT NOT NULL DEFAULT 'null',
  result_json      TEXT NOT NULL DEFAULT '',
  document_json    TEXT NOT NULL DEFAULT '',
  attempts         INTEGER NOT NULL DEFAULT 0,
  lease_owner      TEXT NOT NULL DEFAULT '',
  lease_expires_ms INTEGER NOT NULL DEFAULT 0,
  finished_ms      INTEGER,
  PRIMARY KEY (job_id, run)
);
CREATE INDEX runs_by_lease ON runs(status, lease_expires_ms);  -- requeue_expired
CREATE INDEX runs_by_owner ON runs(lease_owner, status);       -- renew_leases, release_runs

CREATE TABLE events (
  seq    INTEGER PRIMARY KEY AUTOINCREMENT,
  job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  run    INTEGER NOT NULL,                  -- -1 for job-level events
  type   TEXT NOT NULL,
  json   TEXT NOT NULL
);
CREATE INDEX events_by_job ON events(job_id, seq);
CREATE INDEX events_by_run ON events(job_id, run);

CREATE TABLE series (
  job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  run    INTEGER NOT NULL,
  chunk  INTEGER NOT NULL,
  data   BLOB NOT NULL,
  PRIMARY KEY (job_id, run, chunk)
);

CREATE TABLE frames (
  id       TEXT PRIMARY KEY,
  job_id   TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  run      INTEGER NOT NULL,
  t_s      REAL NOT NULL,
  eye      TEXT NOT NULL,
  filtered INTEGER NOT NULL,
  width    INTEGER NOT NULL,
  height   INTEGER NOT NULL,
  png      BLOB NOT NULL
);
CREATE INDEX frames_by_run ON frames(job_id, run, t_s, eye);

CREATE TABLE assets (
  id         TEXT PRIMARY KEY,
  tenant_id  TEXT NOT NULL,
  name       TEXT NOT NULL,
  format     TEXT NOT NULL,
  size_bytes INTEGER NOT NULL,
  info_json  TEXT NOT NULL,
  data       BLOB NOT NULL,
  created_ms INTEGER NOT NULL
);
CREATE INDEX assets_by_tenant ON assets(tenant_id, created_ms);

-- A job's key goes with the job: once deleted, the same key may create a new one.
CREATE TABLE idempotency (
  tenant_id   TEXT NOT NULL,
  key         TEXT NOT NULL,
  body_sha256 TEXT NOT NULL,
  job_id      TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  PRIMARY KEY (tenant_id, key)
);
CREATE INDEX idempotency_by_job ON idempotency(job_id);
)sql";

constexpr std::array<std::string_view, 1> kMigrations = {kVersion1};

}  // namespace

std::span<const std::string_view> migrations() { return kMigrations; }

int latest_schema_version() { return static_cast<int>(kMigrations.size()); }

int schema_version(Connection& connection) { return std::stoi(connection.query_text("PRAGMA user_version")); }

void migrate(Connection& connection) {
  // IMMEDIATE: two processes opening the same old file at once cannot both upgrade it.
  connection.exec("BEGIN IMMEDIATE");
  try {
    const int found = schema_version(connection);
    const int latest = latest_schema_version();
    if (found > latest) {
      throw std::runtime_error("the database " + connection.path() + " has schema version " + std::to_string(found) +
                               ", newer than the " + std::to_string(latest) +
                               " this veritas knows; run a newer veritas-server (or restore a backup)");
    }
    for (int version = found; version < latest; ++version) {
      connection.exec(kMigrations[static_cast<std::size_t>(version)]);
      // PRAGMA takes no bound parameters; the number is ours, not a value from outside.
      connection.exec("PRAGMA user_version = " + std::to_string(version + 1));
    }
    connection.exec("COMMIT");
  } catch (...) {
    if (connection.in_transaction()) connection.exec("ROLLBACK");
    throw;
  }
}

}  // namespace veritas::storage::sqlite
