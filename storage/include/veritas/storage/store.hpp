#pragma once
// The store (DESIGN.md "Inside the server"): tenants and hashed API keys, jobs and their runs (the
// durable queue with leases), stream events, time series, frames, assets and idempotency keys.
// Plain records only: no SQLite type appears here, so that another backend (PostgreSQL with
// FOR UPDATE SKIP LOCKED leases) can implement the same interface.
//
// Every method is safe to call from any thread. Writes return once committed (a job is durable
// before the caller answers 202); the implementation may batch concurrent writes into one
// transaction. Times are milliseconds since the Unix epoch. Ids are opaque strings made by the
// caller. JSON columns hold documents the caller made; the store never parses them.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace veritas::storage {

enum class JobStatus { Queued, Running, Succeeded, Failed, Cancelled };
enum class RunStatus { Queued, Running, Finished, Failed, Cancelled };

std::string_view job_status_name(JobStatus status);  ///< "queued", "running", "succeeded", "failed", "cancelled"
std::optional<JobStatus> job_status_from_name(std::string_view name);
std::string_view run_status_name(RunStatus status);  ///< "queued", "running", "finished", "failed", "cancelled"
bool is_terminal(JobStatus status);

/// Whose rows a read may see: one tenant's, or every tenant's (an admin key).
struct Scope {
  std::string tenant_id;
  bool all_tenants = false;
  static Scope tenant(std::string id) { return {std::move(id), false}; }
  static Scope admin() { return {"", true}; }
};

struct ApiKeyRecord {
  std::string key_hash;  ///< hex SHA-256 of the secret; the secret itself is never stored
  std::string tenant_id;
  std::string name;
  bool admin = false;
  std::int64_t created_ms = 0;
};

struct JobRecord {
  std::int64_t seq = 0;  ///< insertion order (the list's cursor)
  std::string id;
  std::string tenant_id;
  std::string name;
  JobStatus status = JobStatus::Queued;
  std::string spec_json;     ///< the job spec as accepted
  std::string summary_json;  ///< results summary once finished (CONTRACT §4); empty before
  std::string error;         ///< why a failed job failed
  std::string test_hook;     ///< server test hooks only (empty in production)
  int runs_total = 0;
  int runs_done = 0;  ///< runs in a terminal state
  bool cancel_requested = false;
  std::int64_t created_ms = 0;
  std::optional<std::int64_t> started_ms;
  std::optional<std::int64_t> finished_ms;
};

/// One run of a job: user model `user_index` x `repetition`, numbered `run` from 0 in the job.
struct RunPlan {
  int run = 0;
  int user_index = 0;
  int repetition = 0;
  std::string user_model;  ///< the user model's name, for listings
};

struct NewJob {
  std::string id;
  std::string tenant_id;
  std::string name;
  std::string spec_json;
  std::string test_hook;
  std::vector<RunPlan> runs;
  std::vector<std::string> asset_ids;  ///< assets the job uses (an asset in use cannot be deleted)
  std::int64_t created_ms = 0;
  std::optional<std::string> idempotency_key;
  std::string body_sha256;  ///< of the request body, to tell a repeat from a conflicting reuse
};

struct CreateJobResult {
  enum class Kind { Created, Repeated, KeyConflict, QueueFull } kind = Kind::Created;
  std::string job_id;  ///< the new job, or the earlier one for Repeated
};

struct RunRecord {
  std::string job_id;
  int run = 0;
  int user_index = 0;
  int repetition = 0;
  std::string user_model;
  RunStatus status = RunStatus::Queued;
  std::string outcome;       ///< "success" | "failure" once finished; empty otherwise
  double duration_s = 0.0;   ///< simulated
  std::string failure_json;  ///< the failure (task, reason, data) or the worker's reason; "null" if none
  std::string result_json;   ///< the run's result (api's RunResult document) for the summary
  std::string document_json; ///< GET /jobs/{id}/runs/{run}
  int attempts = 0;
  std::string lease_owner;
  std::int64_t lease_expires_ms = 0;
};

/// What a worker needs to run one run.
struct RunClaim {
  std::string job_id;
  std::string tenant_id;
  int run = 0;
  int user_index = 0;
  int repetition = 0;
  int attempt = 1;  ///< 1 for the first try; more after a crash or restart
  std::string spec_json;
  std::string test_hook;
};

struct RunOutcome {
  std::string job_id;
  int run = 0;
  RunStatus status = RunStatus::Finished;  ///< Finished, Failed or Cancelled
  std::string outcome;
  double duration_s = 0.0;
  std::string failure_json = "null";
  std::string result_json;
  std::string document_json;
  std::string run_finished_event_json;  ///< the CONTRACT §3 run_finished message, stored as an event
  std::int64_t finished_ms = 0;
};

struct FinishRunResult {
  bool stored = false;        ///< false: the lease was lost (another attempt owns the run): nothing stored
  bool job_complete = false;  ///< every run of the job is now terminal
};

/// A stream message kept for late joiners (CONTRACT §3): task, frame, run_finished, job_finished.
struct EventRecord {
  std::int64_t seq = 0;  ///< store-assigned, increasing
  std::string job_id;
  int run = -1;          ///< -1 for job-level events
  std::string type;
  std::string json;      ///< the message as sent
};

/// A chunk of a run's time series: the caller's own encoding (samples in order).
struct SeriesChunk {
  std::string job_id;
  int run = 0;
  int chunk = 0;  ///< 0, 1, 2... in time order
  std::string data;
};

struct FrameRecord {
  std::string id;
  std::string job_id;
  int run = 0;
  double t_s = 0.0;
  std::string eye;  ///< "left" | "right"
  bool filtered = true;
  int width = 0;
  int height = 0;
  std::string png;  ///< bytes (empty in listings)
};

struct AssetRecord {
  std::string id;
  std::string tenant_id;
  std::string name;
  std::string format;  ///< obj, stl, gltf, glb, fbx, dae, ply
  std::int64_t size_bytes = 0;
  std::string info_json;  ///< {"vertices","triangles","bounds"} from the import
  std::int64_t created_ms = 0;
};

struct JobPage {
  std::vector<JobRecord> jobs;
  std::optional<std::int64_t> next_cursor;
};

enum class CancelResult { CancelledNow, WillCancel, AlreadyFinished, NotFound };
enum class DeleteResult { Deleted, NotFound, Running };
enum class AssetDeleteResult { Deleted, NotFound, InUse };

class Store {
 public:
  virtual ~Store() = default;

  // Tenants and keys.
  virtual void put_api_key(const ApiKeyRecord& key) = 0;  ///< creates the tenant if new; replaces a key of that hash
  virtual std::optional<ApiKeyRecord> find_api_key(std::string_view key_hash) = 0;
  virtual int count_api_keys() = 0;

  // Jobs: creation is atomic with its runs, the idempotency key and the queue limit
  // (max_queued: jobs queued or running, of every tenant; <= 0 means no limit).
  virtual CreateJobResult create_job(const NewJob& job, int max_queued) = 0;
  virtual std::optional<JobRecord> get_job(const Scope& scope, std::string_view job_id) = 0;
  /// Newest first; `cursor` is a previous page's next_cursor.
  virtual JobPage list_jobs(const Scope& scope, std::optional<JobStatus> status, int limit,
                            std::optional<std::int64_t> cursor) = 0;
  virtual CancelResult cancel_job(const Scope& scope, std::string_view job_id, std::int64_t now_ms,
                                  const std::string& job_finished_event_json) = 0;
  /// Deletes a queued or finished job with all its runs, events, series and frames.
  virtual DeleteResult delete_job(const Scope& scope, std::string_view job_id) = 0;
  /// Marks the job terminal with its summary (and error); appends the job_finished event.
  virtual void finish_job(std::string_view job_id, JobStatus status, const std::string& summary_json,
                          const std::string& error, std::int64_t now_ms, const std::string& job_finished_event_json) = 0;
  /// Jobs whose every run is terminal but which are not finished (after a crash between the two).
  virtual std::vector<std::string> jobs_to_finish() = 0;

  // The queue. A claim takes the oldest queued run of the oldest unfinished job that is not being
  // cancelled, under a lease; it deletes what an earlier attempt of that run left (events, series,
  // frames), so nothing is stored twice.
  virtual std::optional<RunClaim> claim_run(std::string_view owner, std::int64_t now_ms, std::int64_t lease_ms) = 0;
  /// Extends every lease `owner` holds; returns the job ids among them whose cancellation was asked.
  virtual std::vector<std::string> renew_leases(std::string_view owner, std::int64_t now_ms, std::int64_t lease_ms) = 0;
  /// Running runs whose lease expired go back to the queue; returns how many.
  virtual int requeue_expired(std::int64_t now_ms) = 0;
  /// Gives every run `owner` holds back to the queue (graceful shutdown).
  virtual int release_runs(std::string_view owner) = 0;
  /// Stores a run's outcome if `owner` still holds its lease (never twice).
  virtual FinishRunResult finish_run(std::string_view owner, const RunOutcome& outcome) = 0;
  virtual std::vector<RunRecord> list_runs(std::string_view job_id) = 0;
  virtual std::optional<RunRecord> get_run(std::string_view job_id, int run) = 0;
  /// Queued + running jobs (the queue depth) and jobs by state.
  virtual std::map<std::string, int> jobs_by_status() = 0;

  // Stream events, series, frames.
  virtual void append_events(const std::vector<EventRecord>& events) = 0;
  virtual std::vector<EventRecord> list_events(std::string_view job_id, std::int64_t after_seq = 0) = 0;
  virtual void append_series(const std::vector<SeriesChunk>& chunks) = 0;
  virtual std::vector<SeriesChunk> list_series(std::string_view job_id, int run) = 0;
  virtual void put_frames(const std::vector<FrameRecord>& frames) = 0;
  /// Without their bytes.
  virtual std::vector<FrameRecord> list_frames(std::string_view job_id, int run) = 0;
  /// With its bytes, if the frame's job is in scope.
  virtual std::optional<FrameRecord> get_frame(const Scope& scope, std::string_view frame_id) = 0;
  virtual int count_frames(std::string_view job_id, int run) = 0;

  // Assets (mesh files).
  virtual void put_asset(const AssetRecord& asset, const std::string& data) = 0;
  virtual std::vector<AssetRecord> list_assets(const Scope& scope) = 0;
  virtual std::optional<AssetRecord> get_asset(const Scope& scope, std::string_view asset_id) = 0;
  virtual std::optional<std::string> asset_data(const Scope& scope, std::string_view asset_id) = 0;
  virtual int count_assets(std::string_view tenant_id) = 0;
  /// InUse while a queued or running job uses it.
  virtual AssetDeleteResult delete_asset(const Scope& scope, std::string_view asset_id) = 0;

  /// A WAL checkpoint now (the implementation also runs them periodically).
  virtual void checkpoint() = 0;
};

struct SqliteOptions {
  std::string path;                 ///< the database file (its directory exists)
  int read_connections = 4;         ///< readers, each on its own connection
  int checkpoint_every_s = 30;      ///< periodic PASSIVE checkpoints by the writer
  int busy_timeout_ms = 5000;
};

/// The embedded default: SQLite in WAL mode, BEGIN IMMEDIATE write transactions from one writer
/// thread that batches, readers on their own connections, migrations by PRAGMA user_version.
/// Throws std::runtime_error when the database cannot be opened or migrated.
std::unique_ptr<Store> open_sqlite_store(const SqliteOptions& options);

}  // namespace veritas::storage
