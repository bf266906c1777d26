#include "sqlite_store.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "batch_writer.hpp"
#include "migrations.hpp"
#include "reader_pool.hpp"
#include "sqlite_connection.hpp"

namespace veritas::storage {
namespace {

using sqlite::Blob;
using sqlite::Connection;
using sqlite::Statement;

// Column lists shared by several queries, spliced in at compile time (literals, never values), so
// that each query is one constant text: the prepared-statement cache's key.
#define VERITAS_JOB_COLUMNS                                                                                    \
  "seq, id, tenant_id, name, status, spec_json, summary_json, error, test_hook, runs_total, runs_done, " \
  "cancel_requested, created_ms, started_ms, finished_ms"
#define VERITAS_RUN_COLUMNS                                                                                   \
  "job_id, run, user_index, repetition, user_model, status, outcome, duration_s, failure_json, result_json, " \
  "document_json, attempts, lease_owner, lease_expires_ms"

/// Prefixes the failing operation to the message, so a log says which store call failed.
template <class F>
auto write(sqlite::BatchWriter& writer, std::string_view operation, F&& op) {
  try {
    return writer.write(std::forward<F>(op));
  } catch (const std::runtime_error& error) {
    throw std::runtime_error(std::string(operation) + ": " + error.what());
  }
}

template <class F>
auto read(sqlite::ReaderPool& readers, std::string_view operation, F&& query) {
  try {
    return readers.read(std::forward<F>(query));
  } catch (const std::runtime_error& error) {
    throw std::runtime_error(std::string(operation) + ": " + error.what());
  }
}

JobStatus job_status_column(const Statement& row, int column) {
  const std::string name = row.text(column);
  if (auto status = job_status_from_name(name)) return *status;
  throw std::runtime_error("unknown job status '" + name + "' in the database");
}

RunStatus run_status_column(const Statement& row, int column) {
  const std::string name = row.text(column);
  for (RunStatus status : {RunStatus::Queued, RunStatus::Running, RunStatus::Finished, RunStatus::Failed,
                           RunStatus::Cancelled}) {
    if (run_status_name(status) == name) return status;
  }
  throw std::runtime_error("unknown run status '" + name + "' in the database");
}

JobRecord job_row(const Statement& row) {
  JobRecord job;
  job.seq = row.int64(0);
  job.id = row.text(1);
  job.tenant_id = row.text(2);
  job.name = row.text(3);
  job.status = job_status_column(row, 4);
  job.spec_json = row.text(5);
  job.summary_json = row.text(6);
  job.error = row.text(7);
  job.test_hook = row.text(8);
  job.runs_total = row.integer(9);
  job.runs_done = row.integer(10);
  job.cancel_requested = row.integer(11) != 0;
  job.created_ms = row.int64(12);
  job.started_ms = row.optional_int64(13);
  job.finished_ms = row.optional_int64(14);
  return job;
}

RunRecord run_row(const Statement& row) {
  RunRecord run;
  run.job_id = row.text(0);
  run.run = row.integer(1);
  run.user_index = row.integer(2);
  run.repetition = row.integer(3);
  run.user_model = row.text(4);
  run.status = run_status_column(row, 5);
  run.outcome = row.text(6);
  run.duration_s = row.real(7);
  run.failure_json = row.text(8);
  run.result_json = row.text(9);
  run.document_json = row.text(10);
  run.attempts = row.integer(11);
  run.lease_owner = row.text(12);
  run.lease_expires_ms = row.int64(13);
  return run;
}

/// id, job_id, run, t_s, eye, filtered, width, height [, png]
FrameRecord frame_row(const Statement& row, bool with_png) {
  FrameRecord frame;
  frame.id = row.text(0);
  frame.job_id = row.text(1);
  frame.run = row.integer(2);
  frame.t_s = row.real(3);
  frame.eye = row.text(4);
  frame.filtered = row.integer(5) != 0;
  frame.width = row.integer(6);
  frame.height = row.integer(7);
  if (with_png) frame.png = row.blob(8);
  return frame;
}

/// id, tenant_id, name, format, size_bytes, info_json, created_ms
AssetRecord asset_row(const Statement& row) {
  AssetRecord asset;
  asset.id = row.text(0);
  asset.tenant_id = row.text(1);
  asset.name = row.text(2);
  asset.format = row.text(3);
  asset.size_bytes = row.int64(4);
  asset.info_json = row.text(5);
  asset.created_ms = row.int64(6);
  return asset;
}

bool is_terminal_run(RunStatus status) {
  return status == RunStatus::Finished || status == RunStatus::Failed || status == RunStatus::Cancelled;
}

// --- Pieces of write transactions ----------------------------------------------------------------

/// runs_done is recounted rather than incremented: whichever path makes a run terminal (a worker,
/// a cancel, a lease taken back from a cancelled job), the count cannot drift.
void refresh_runs_done(Connection& db, std::string_view job_id) {
  db.prepare(
        "UPDATE jobs SET runs_done = (SELECT COUNT(*) FROM runs WHERE runs.job_id = ?1 AND runs.status IN "
        "('finished', 'failed', 'cancelled')) WHERE id = ?1",
        job_id)
      .run();
}

void insert_event(Connection& db, std::string_view job_id, int run, std::string_view type, std::string_view json) {
  db.prepare("INSERT INTO events (job_id, run, type, json) VALUES (?1, ?2, ?3, ?4)", job_id, run, type, json).run();
}

void cancel_queued_runs(Connection& db, std::string_view job_id, std::int64_t now_ms) {
  db.prepare("UPDATE runs SET status = 'cancelled', finished_ms = ?2 WHERE job_id = ?1 AND status = 'queued'", job_id,
             now_ms)
      .run();
}

/// The job's status, if it exists and `scope` may see it.
std::optional<JobStatus> scoped_job_status(Connection& db, const Scope& scope, std::string_view job_id) {
  Statement row =
      db.prepare("SELECT status FROM jobs WHERE id = ?1 AND (?2 OR tenant_id = ?3)", job_id, scope.all_tenants,
                 scope.tenant_id);
  if (!row.step()) return std::nullopt;
  return job_status_column(row, 0);
}

/// Running runs matching `expired_before` (all of `owner`'s when owner is set) lose their lease.
/// A run of a job being cancelled is cancelled rather than queued: nobody would claim it again.
int take_back_leases(Connection& db, std::optional<std::int64_t> expired_before, std::optional<std::string_view> owner) {
  const std::int64_t before = expired_before.value_or(std::numeric_limits<std::int64_t>::max());
  std::set<std::string> cancelled_jobs;
  int taken = 0;
  {
    Statement cancelled = db.prepare(
        "UPDATE runs SET status = 'cancelled', lease_owner = '', lease_expires_ms = 0 "
        "WHERE status = 'running' AND lease_expires_ms < ?1 AND (?2 IS NULL OR lease_owner = ?2) "
        "AND job_id IN (SELECT id FROM jobs WHERE cancel_requested = 1) RETURNING job_id",
        before, owner);
    for (; cancelled.step(); ++taken) cancelled_jobs.insert(cancelled.text(0));
  }
  for (const std::string& job_id : cancelled_jobs) refresh_runs_done(db, job_id);
  db.prepare(
        "UPDATE runs SET status = 'queued', lease_owner = '', lease_expires_ms = 0 "
        "WHERE status = 'running' AND lease_expires_ms < ?1 AND (?2 IS NULL OR lease_owner = ?2)",
        before, owner)
      .run();
  taken += db.changes();
  return taken;
}

}  // namespace

// --- Open and close --------------------------------------------------------------------------------

SqliteStore::SqliteStore(const SqliteOptions& options) {
  auto connection = std::make_unique<Connection>(options.path, sqlite::OpenMode::ReadWrite, options.busy_timeout_ms);
  // WAL: readers never block the writer nor it them. FULL: the WAL is synced at every commit, so
  // an accepted job survives a power cut, not only a crash of the process.
  const std::string journal_mode = connection->query_text("PRAGMA journal_mode = WAL");
  if (journal_mode != "wal") {
    throw std::runtime_error("sqlite: " + options.path + " cannot use WAL (journal_mode is '" + journal_mode +
                             "'); is it on a network file system?");
  }
  connection->exec("PRAGMA synchronous = FULL");
  connection->exec("PRAGMA foreign_keys = ON");
  sqlite::migrate(*connection);

  writer_ = std::make_unique<sqlite::BatchWriter>(std::move(connection),
                                                  std::chrono::milliseconds(1000LL * options.checkpoint_every_s));
  readers_ = std::make_unique<sqlite::ReaderPool>(options.path, options.read_connections, options.busy_timeout_ms);
}

SqliteStore::~SqliteStore() {
  writer_->stop();   // commits what is queued, then a TRUNCATE checkpoint
  readers_.reset();  // readers first: the last connection to close removes the -wal and -shm files
  writer_.reset();
}

std::unique_ptr<Store> open_sqlite_store(const SqliteOptions& options) { return std::make_unique<SqliteStore>(options); }

// --- Tenants and keys ------------------------------------------------------------------------------

void SqliteStore::put_api_key(const ApiKeyRecord& key) {
  write(*writer_, "put_api_key", [&](Connection& db) {
    db.prepare("INSERT INTO tenants (id, name, created_ms) VALUES (?1, ?1, ?2) ON CONFLICT (id) DO NOTHING",
               key.tenant_id, key.created_ms)
        .run();
    db.prepare(
          "INSERT INTO api_keys (key_hash, tenant_id, name, admin, created_ms) VALUES (?1, ?2, ?3, ?4, ?5) "
          "ON CONFLICT (key_hash) DO UPDATE SET tenant_id = excluded.tenant_id, name = excluded.name, "
          "admin = excluded.admin, created_ms = excluded.created_ms",
          key.key_hash, key.tenant_id, key.name, key.admin, key.created_ms)
        .run();
  });
}

std::optional<ApiKeyRecord> SqliteStore::find_api_key(std::string_view key_hash) {
  return read(*readers_, "find_api_key", [&](Connection& db) -> std::optional<ApiKeyRecord> {
    Statement row =
        db.prepare("SELECT key_hash, tenant_id, name, admin, created_ms FROM api_keys WHERE key_hash = ?1", key_hash);
    if (!row.step()) return std::nullopt;
    return ApiKeyRecord{row.text(0), row.text(1), row.text(2), row.integer(3) != 0, row.int64(4)};
  });
}

int SqliteStore::count_api_keys() {
  return read(*readers_, "count_api_keys", [](Connection& db) {
    Statement row = db.prepare("SELECT COUNT(*) FROM api_keys");
    row.step();
    return row.integer(0);
  });
}

// --- Jobs ----------------------------------------------------------------------------------------

CreateJobResult SqliteStore::create_job(const NewJob& job, int max_queued) {
  return write(*writer_, "create_job", [&](Connection& db) -> CreateJobResult {
    using Kind = CreateJobResult::Kind;
    if (job.idempotency_key) {
      Statement earlier = db.prepare("SELECT body_sha256, job_id FROM idempotency WHERE tenant_id = ?1 AND key = ?2",
                                     job.tenant_id, *job.idempotency_key);
      if (earlier.step()) {
        if (earlier.text(0) == job.body_sha256) return {Kind::Repeated, earlier.text(1)};
        return {Kind::KeyConflict, ""};
      }
    }
    if (max_queued > 0) {
      Statement depth = db.prepare("SELECT COUNT(*) FROM jobs WHERE status IN ('queued', 'running')");
      depth.step();
      if (depth.int64(0) >= max_queued) return {Kind::QueueFull, ""};
    }
    db.prepare(
          "INSERT INTO jobs (id, tenant_id, name, status, spec_json, test_hook, runs_total, created_ms) "
          "VALUES (?1, ?2, ?3, 'queued', ?4, ?5, ?6, ?7)",
          job.id, job.tenant_id, job.name, job.spec_json, job.test_hook, static_cast<int>(job.runs.size()),
          job.created_ms)
        .run();
    for (const RunPlan& run : job.runs) {
      db.prepare(
            "INSERT INTO runs (job_id, run, user_index, repetition, user_model, status) "
            "VALUES (?1, ?2, ?3, ?4, ?5, 'queued')",
            job.id, run.run, run.user_index, run.repetition, run.user_model)
          .run();
    }
    for (const std::string& asset_id : job.asset_ids) {
      db.prepare("INSERT OR IGNORE INTO job_assets (job_id, asset_id) VALUES (?1, ?2)", job.id, asset_id).run();
    }
    if (job.idempotency_key) {
      db.prepare("INSERT INTO idempotency (tenant_id, key, body_sha256, job_id) VALUES (?1, ?2, ?3, ?4)",
                 job.tenant_id, *job.idempotency_key, job.body_sha256, job.id)
          .run();
    }
    return {Kind::Created, job.id};
  });
}

std::optional<JobRecord> SqliteStore::get_job(const Scope& scope, std::string_view job_id) {
  return read(*readers_, "get_job", [&](Connection& db) -> std::optional<JobRecord> {
    Statement row = db.prepare("SELECT " VERITAS_JOB_COLUMNS " FROM jobs WHERE id = ?1 AND (?2 OR tenant_id = ?3)",
                               job_id, scope.all_tenants, scope.tenant_id);
    if (!row.step()) return std::nullopt;
    return job_row(row);
  });
}

JobPage SqliteStore::list_jobs(const Scope& scope, std::optional<JobStatus> status, int limit,
                               std::optional<std::int64_t> cursor) {
  const int page_size = std::clamp(limit, 1, 1000);
  const std::int64_t before_seq = cursor.value_or(std::numeric_limits<std::int64_t>::max());
  std::optional<std::string_view> status_name;
  if (status) status_name = job_status_name(*status);

  return read(*readers_, "list_jobs", [&](Connection& db) {
    // One row more than asked says whether another page exists.
    Statement rows =
        scope.all_tenants
            ? db.prepare("SELECT " VERITAS_JOB_COLUMNS
                         " FROM jobs WHERE seq < ?1 AND (?2 IS NULL OR status = ?2) ORDER BY seq DESC LIMIT ?3",
                         before_seq, status_name, page_size + 1)
            : db.prepare("SELECT " VERITAS_JOB_COLUMNS
                         " FROM jobs WHERE tenant_id = ?1 AND seq < ?2 AND (?3 IS NULL OR status = ?3) "
                         "ORDER BY seq DESC LIMIT ?4",
                         scope.tenant_id, before_seq, status_name, page_size + 1);
    JobPage page;
    while (rows.step()) page.jobs.push_back(job_row(rows));
    if (static_cast<int>(page.jobs.size()) > page_size) {
      page.jobs.pop_back();
      page.next_cursor = page.jobs.back().seq;
    }
    return page;
  });
}

CancelResult SqliteStore::cancel_job(const Scope& scope, std::string_view job_id, std::int64_t now_ms,
                                     const std::string& job_finished_event_json) {
  return write(*writer_, "cancel_job", [&](Connection& db) {
    const std::optional<JobStatus> status = scoped_job_status(db, scope, job_id);
    if (!status) return CancelResult::NotFound;
    if (is_terminal(*status)) return CancelResult::AlreadyFinished;

    cancel_queued_runs(db, job_id, now_ms);
    if (*status == JobStatus::Queued) {
      db.prepare("UPDATE jobs SET status = 'cancelled', finished_ms = ?2 WHERE id = ?1", job_id, now_ms).run();
      refresh_runs_done(db, job_id);
      insert_event(db, job_id, -1, "job_finished", job_finished_event_json);
      return CancelResult::CancelledNow;
    }
    // Running: the workers see the request at their next lease renewal and stop at a step.
    db.prepare("UPDATE jobs SET cancel_requested = 1 WHERE id = ?1", job_id).run();
    refresh_runs_done(db, job_id);
    return CancelResult::WillCancel;
  });
}

DeleteResult SqliteStore::delete_job(const Scope& scope, std::string_view job_id) {
  return write(*writer_, "delete_job", [&](Connection& db) {
    const std::optional<JobStatus> status = scoped_job_status(db, scope, job_id);
    if (!status) return DeleteResult::NotFound;
    if (*status == JobStatus::Running) return DeleteResult::Running;
    // Runs, events, series, frames, job_assets and the idempotency key go by ON DELETE CASCADE.
    db.prepare("DELETE FROM jobs WHERE id = ?1", job_id).run();
    return DeleteResult::Deleted;
  });
}

void SqliteStore::finish_job(std::string_view job_id, JobStatus status, const std::string& summary_json,
                             const std::string& error, std::int64_t now_ms, const std::string& job_finished_event_json) {
  if (!is_terminal(status)) throw std::invalid_argument("finish_job: the status must be terminal");
  write(*writer_, "finish_job", [&](Connection& db) {
    db.prepare("UPDATE jobs SET status = ?2, summary_json = ?3, error = ?4, finished_ms = ?5 WHERE id = ?1", job_id,
               job_status_name(status), summary_json, error, now_ms)
        .run();
    if (db.changes() == 0) return;  // deleted meanwhile: nothing to finish
    // A finished job has no queued run left (a failed job may stop before its last runs).
    cancel_queued_runs(db, job_id, now_ms);
    refresh_runs_done(db, job_id);
    insert_event(db, job_id, -1, "job_finished", job_finished_event_json);
  });
}

std::vector<std::string> SqliteStore::jobs_to_finish() {
  return read(*readers_, "jobs_to_finish", [](Connection& db) {
    Statement rows = db.prepare(
        "SELECT j.id FROM jobs j WHERE j.status IN ('queued', 'running') "
        "AND EXISTS (SELECT 1 FROM runs r WHERE r.job_id = j.id) "
        "AND NOT EXISTS (SELECT 1 FROM runs r WHERE r.job_id = j.id AND r.status IN ('queued', 'running')) "
        "ORDER BY j.seq");
    std::vector<std::string> ids;
    while (rows.step()) ids.push_back(rows.text(0));
    return ids;
  });
}

// --- The queue -----------------------------------------------------------------------------------

std::optional<RunClaim> SqliteStore::claim_run(std::string_view owner, std::int64_t now_ms, std::int64_t lease_ms) {
  return write(*writer_, "claim_run", [&](Connection& db) -> std::optional<RunClaim> {
    RunClaim claim;
    {
      // Only the keys here: the spec (large) is read for the one job chosen.
      Statement next = db.prepare(
          "SELECT r.job_id, r.run, r.user_index, r.repetition, r.attempts FROM jobs j JOIN runs r ON r.job_id = j.id "
          "WHERE j.status IN ('queued', 'running') AND j.cancel_requested = 0 AND r.status = 'queued' "
          "ORDER BY j.seq, r.run LIMIT 1");
      if (!next.step()) return std::nullopt;
      claim.job_id = next.text(0);
      claim.run = next.integer(1);
      claim.user_index = next.integer(2);
      claim.repetition = next.integer(3);
      claim.attempt = next.integer(4) + 1;
    }
    {
      Statement job = db.prepare("SELECT tenant_id, spec_json, test_hook FROM jobs WHERE id = ?1", claim.job_id);
      job.step();
      claim.tenant_id = job.text(0);
      claim.spec_json = job.text(1);
      claim.test_hook = job.text(2);
    }
    db.prepare(
          "UPDATE runs SET status = 'running', lease_owner = ?3, lease_expires_ms = ?4, attempts = attempts + 1 "
          "WHERE job_id = ?1 AND run = ?2",
          claim.job_id, claim.run, owner, now_ms + lease_ms)
        .run();
    db.prepare("UPDATE jobs SET status = 'running', started_ms = COALESCE(started_ms, ?2) WHERE id = ?1", claim.job_id,
               now_ms)
        .run();
    // What an earlier attempt of this run stored is replaced by this attempt's: never twice.
    db.prepare("DELETE FROM events WHERE job_id = ?1 AND run = ?2", claim.job_id, claim.run).run();
    db.prepare("DELETE FROM series WHERE job_id = ?1 AND run = ?2", claim.job_id, claim.run).run();
    db.prepare("DELETE FROM frames WHERE job_id = ?1 AND run = ?2", claim.job_id, claim.run).run();
    return claim;
  });
}

std::vector<std::string> SqliteStore::renew_leases(std::string_view owner, std::int64_t now_ms, std::int64_t lease_ms) {
  return write(*writer_, "renew_leases", [&](Connection& db) {
    db.prepare("UPDATE runs SET lease_expires_ms = ?2 WHERE lease_owner = ?1 AND status = 'running'", owner,
               now_ms + lease_ms)
        .run();
    Statement rows = db.prepare(
        "SELECT DISTINCT r.job_id FROM runs r JOIN jobs j ON j.id = r.job_id "
        "WHERE r.lease_owner = ?1 AND r.status = 'running' AND j.cancel_requested = 1 ORDER BY r.job_id",
        owner);
    std::vector<std::string> cancelled;
    while (rows.step()) cancelled.push_back(rows.text(0));
    return cancelled;
  });
}

int SqliteStore::requeue_expired(std::int64_t now_ms) {
  return write(*writer_, "requeue_expired",
               [&](Connection& db) { return take_back_leases(db, now_ms, std::nullopt); });
}

int SqliteStore::release_runs(std::string_view owner) {
  return write(*writer_, "release_runs", [&](Connection& db) { return take_back_leases(db, std::nullopt, owner); });
}

FinishRunResult SqliteStore::finish_run(std::string_view owner, const RunOutcome& outcome) {
  if (!is_terminal_run(outcome.status)) {
    throw std::invalid_argument("finish_run: the status must be finished, failed or cancelled");
  }
  return write(*writer_, "finish_run", [&](Connection& db) -> FinishRunResult {
    {
      Statement held = db.prepare(
          "SELECT 1 FROM runs WHERE job_id = ?1 AND run = ?2 AND status = 'running' AND lease_owner = ?3",
          outcome.job_id, outcome.run, owner);
      if (!held.step()) return {false, false};  // the lease went to another attempt
    }
    db.prepare(
          "UPDATE runs SET status = ?3, outcome = ?4, duration_s = ?5, failure_json = ?6, result_json = ?7, "
          "document_json = ?8, finished_ms = ?9, lease_owner = '', lease_expires_ms = 0 "
          "WHERE job_id = ?1 AND run = ?2",
          outcome.job_id, outcome.run, run_status_name(outcome.status), outcome.outcome, outcome.duration_s,
          outcome.failure_json, outcome.result_json, outcome.document_json, outcome.finished_ms)
        .run();
    refresh_runs_done(db, outcome.job_id);
    insert_event(db, outcome.job_id, outcome.run, "run_finished", outcome.run_finished_event_json);
    Statement open = db.prepare(
        "SELECT NOT EXISTS (SELECT 1 FROM runs WHERE job_id = ?1 AND status IN ('queued', 'running'))",
        outcome.job_id);
    open.step();
    return {true, open.integer(0) != 0};
  });
}

std::vector<RunRecord> SqliteStore::list_runs(std::string_view job_id) {
  return read(*readers_, "list_runs", [&](Connection& db) {
    Statement rows = db.prepare("SELECT " VERITAS_RUN_COLUMNS " FROM runs WHERE job_id = ?1 ORDER BY run", job_id);
    std::vector<RunRecord> runs;
    while (rows.step()) runs.push_back(run_row(rows));
    return runs;
  });
}

std::optional<RunRecord> SqliteStore::get_run(std::string_view job_id, int run) {
  return read(*readers_, "get_run", [&](Connection& db) -> std::optional<RunRecord> {
    Statement row =
        db.prepare("SELECT " VERITAS_RUN_COLUMNS " FROM runs WHERE job_id = ?1 AND run = ?2", job_id, run);
    if (!row.step()) return std::nullopt;
    return run_row(row);
  });
}

std::map<std::string, int> SqliteStore::jobs_by_status() {
  return read(*readers_, "jobs_by_status", [](Connection& db) {
    std::map<std::string, int> counts;
    for (JobStatus status :
         {JobStatus::Queued, JobStatus::Running, JobStatus::Succeeded, JobStatus::Failed, JobStatus::Cancelled}) {
      counts[std::string(job_status_name(status))] = 0;
    }
    Statement rows = db.prepare("SELECT status, COUNT(*) FROM jobs GROUP BY status");
    while (rows.step()) counts[rows.text(0)] = rows.integer(1);
    return counts;
  });
}

// --- Events, series, frames ------------------------------------------------------------------------

void SqliteStore::append_events(const std::vector<EventRecord>& events) {
  if (events.empty()) return;
  write(*writer_, "append_events", [&](Connection& db) {
    for (const EventRecord& event : events) insert_event(db, event.job_id, event.run, event.type, event.json);
  });
}

std::vector<EventRecord> SqliteStore::list_events(std::string_view job_id, std::int64_t after_seq) {
  return read(*readers_, "list_events", [&](Connection& db) {
    Statement rows = db.prepare(
        "SELECT seq, job_id, run, type, json FROM events WHERE job_id = ?1 AND seq > ?2 ORDER BY seq", job_id,
        after_seq);
    std::vector<EventRecord> events;
    while (rows.step()) events.push_back({rows.int64(0), rows.text(1), rows.integer(2), rows.text(3), rows.text(4)});
    return events;
  });
}

void SqliteStore::append_series(const std::vector<SeriesChunk>& chunks) {
  if (chunks.empty()) return;
  write(*writer_, "append_series", [&](Connection& db) {
    for (const SeriesChunk& chunk : chunks) {
      db.prepare("INSERT INTO series (job_id, run, chunk, data) VALUES (?1, ?2, ?3, ?4)", chunk.job_id, chunk.run,
                 chunk.chunk, Blob{chunk.data})
          .run();
    }
  });
}

std::vector<SeriesChunk> SqliteStore::list_series(std::string_view job_id, int run) {
  return read(*readers_, "list_series", [&](Connection& db) {
    Statement rows = db.prepare(
        "SELECT job_id, run, chunk, data FROM series WHERE job_id = ?1 AND run = ?2 ORDER BY chunk", job_id, run);
    std::vector<SeriesChunk> chunks;
    while (rows.step()) chunks.push_back({rows.text(0), rows.integer(1), rows.integer(2), rows.blob(3)});
    return chunks;
  });
}

void SqliteStore::put_frames(const std::vector<FrameRecord>& frames) {
  if (frames.empty()) return;
  write(*writer_, "put_frames", [&](Connection& db) {
    for (const FrameRecord& frame : frames) {
      db.prepare(
            "INSERT INTO frames (id, job_id, run, t_s, eye, filtered, width, height, png) "
            "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
            frame.id, frame.job_id, frame.run, frame.t_s, frame.eye, frame.filtered, frame.width, frame.height,
            Blob{frame.png})
          .run();
    }
  });
}

std::vector<FrameRecord> SqliteStore::list_frames(std::string_view job_id, int run) {
  return read(*readers_, "list_frames", [&](Connection& db) {
    Statement rows = db.prepare(
        "SELECT id, job_id, run, t_s, eye, filtered, width, height FROM frames WHERE job_id = ?1 AND run = ?2 "
        "ORDER BY t_s, eye",
        job_id, run);
    std::vector<FrameRecord> frames;
    while (rows.step()) frames.push_back(frame_row(rows, false));
    return frames;
  });
}

std::optional<FrameRecord> SqliteStore::get_frame(const Scope& scope, std::string_view frame_id) {
  return read(*readers_, "get_frame", [&](Connection& db) -> std::optional<FrameRecord> {
    Statement row = db.prepare(
        "SELECT f.id, f.job_id, f.run, f.t_s, f.eye, f.filtered, f.width, f.height, f.png FROM frames f "
        "JOIN jobs j ON j.id = f.job_id WHERE f.id = ?1 AND (?2 OR j.tenant_id = ?3)",
        frame_id, scope.all_tenants, scope.tenant_id);
    if (!row.step()) return std::nullopt;
    return frame_row(row, true);
  });
}

int SqliteStore::count_frames(std::string_view job_id, int run) {
  return read(*readers_, "count_frames", [&](Connection& db) {
    Statement row = db.prepare("SELECT COUNT(*) FROM frames WHERE job_id = ?1 AND run = ?2", job_id, run);
    row.step();
    return row.integer(0);
  });
}

// --- Assets --------------------------------------------------------------------------------------

void SqliteStore::put_asset(const AssetRecord& asset, const std::string& data) {
  write(*writer_, "put_asset", [&](Connection& db) {
    db.prepare(
          "INSERT INTO assets (id, tenant_id, name, format, size_bytes, info_json, data, created_ms) "
          "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)",
          asset.id, asset.tenant_id, asset.name, asset.format, asset.size_bytes, asset.info_json, Blob{data},
          asset.created_ms)
        .run();
  });
}

std::vector<AssetRecord> SqliteStore::list_assets(const Scope& scope) {
  return read(*readers_, "list_assets", [&](Connection& db) {
    Statement rows = db.prepare(
        "SELECT id, tenant_id, name, format, size_bytes, info_json, created_ms FROM assets "
        "WHERE (?1 OR tenant_id = ?2) ORDER BY created_ms DESC, rowid DESC",
        scope.all_tenants, scope.tenant_id);
    std::vector<AssetRecord> assets;
    while (rows.step()) assets.push_back(asset_row(rows));
    return assets;
  });
}

std::optional<AssetRecord> SqliteStore::get_asset(const Scope& scope, std::string_view asset_id) {
  return read(*readers_, "get_asset", [&](Connection& db) -> std::optional<AssetRecord> {
    Statement row = db.prepare(
        "SELECT id, tenant_id, name, format, size_bytes, info_json, created_ms FROM assets "
        "WHERE id = ?1 AND (?2 OR tenant_id = ?3)",
        asset_id, scope.all_tenants, scope.tenant_id);
    if (!row.step()) return std::nullopt;
    return asset_row(row);
  });
}

std::optional<std::string> SqliteStore::asset_data(const Scope& scope, std::string_view asset_id) {
  return read(*readers_, "asset_data", [&](Connection& db) -> std::optional<std::string> {
    Statement row = db.prepare("SELECT data FROM assets WHERE id = ?1 AND (?2 OR tenant_id = ?3)", asset_id,
                               scope.all_tenants, scope.tenant_id);
    if (!row.step()) return std::nullopt;
    return row.blob(0);
  });
}

int SqliteStore::count_assets(std::string_view tenant_id) {
  return read(*readers_, "count_assets", [&](Connection& db) {
    Statement row = db.prepare("SELECT COUNT(*) FROM assets WHERE tenant_id = ?1", tenant_id);
    row.step();
    return row.integer(0);
  });
}

AssetDeleteResult SqliteStore::delete_asset(const Scope& scope, std::string_view asset_id) {
  return write(*writer_, "delete_asset", [&](Connection& db) {
    {
      Statement found = db.prepare("SELECT 1 FROM assets WHERE id = ?1 AND (?2 OR tenant_id = ?3)", asset_id,
                                   scope.all_tenants, scope.tenant_id);
      if (!found.step()) return AssetDeleteResult::NotFound;
    }
    {
      Statement used = db.prepare(
          "SELECT EXISTS (SELECT 1 FROM job_assets ja JOIN jobs j ON j.id = ja.job_id "
          "WHERE ja.asset_id = ?1 AND j.status IN ('queued', 'running'))",
          asset_id);
      used.step();
      if (used.integer(0) != 0) return AssetDeleteResult::InUse;
    }
    db.prepare("DELETE FROM assets WHERE id = ?1", asset_id).run();
    return AssetDeleteResult::Deleted;
  });
}

void SqliteStore::checkpoint() {
  // TRUNCATE waits for readers to move on, then empties the WAL; it cannot run inside a transaction.
  try {
    writer_->outside_transaction([](Connection& db) { db.wal_checkpoint(true); });
  } catch (const std::runtime_error& error) {
    throw std::runtime_error(std::string("checkpoint: ") + error.what());
  }
}

// --- For tests -----------------------------------------------------------------------------------

std::int64_t SqliteStore::write_transactions() const { return writer_->transactions(); }
std::int64_t SqliteStore::write_ops_committed() const { return writer_->ops_committed(); }
std::size_t SqliteStore::queued_write_ops() const { return writer_->queued(); }
void SqliteStore::pause_writer() { writer_->pause(); }
void SqliteStore::resume_writer() { writer_->resume(); }

void SqliteStore::write_for_test(const std::function<void()>& inside) {
  writer_->write([&](Connection&) { inside(); });
}

int SqliteStore::schema_version() {
  return readers_->read([](Connection& db) { return sqlite::schema_version(db); });
}

int SqliteStore::latest_schema_version() { return sqlite::latest_schema_version(); }

}  // namespace veritas::storage
