#pragma once
// The SQLite Store (internal header: the server uses open_sqlite_store and the Store interface;
// tests include this for the counters and hooks at the end, which prove batching and isolation).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>

#include "veritas/storage/store.hpp"

namespace veritas::storage {

namespace sqlite {
class BatchWriter;
class ReaderPool;
}  // namespace sqlite

class SqliteStore final : public Store {
 public:
  /// Opens (creating if missing) and migrates the database; throws std::runtime_error.
  explicit SqliteStore(const SqliteOptions& options);
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;
  /// Commits what is queued, checkpoints (TRUNCATE) and closes every connection.
  ~SqliteStore() override;

  void put_api_key(const ApiKeyRecord& key) override;
  std::optional<ApiKeyRecord> find_api_key(std::string_view key_hash) override;
  int count_api_keys() override;

  CreateJobResult create_job(const NewJob& job, int max_queued) override;
  std::optional<JobRecord> get_job(const Scope& scope, std::string_view job_id) override;
  JobPage list_jobs(const Scope& scope, std::optional<JobStatus> status, int limit,
                    std::optional<std::int64_t> cursor) override;
  CancelResult cancel_job(const Scope& scope, std::string_view job_id, std::int64_t now_ms,
                          const std::string& job_finished_event_json) override;
  DeleteResult delete_job(const Scope& scope, std::string_view job_id) override;
  void finish_job(std::string_view job_id, JobStatus status, const std::string& summary_json, const std::string& error,
                  std::int64_t now_ms, const std::string& job_finished_event_json) override;
  std::vector<std::string> jobs_to_finish() override;

  std::optional<RunClaim> claim_run(std::string_view owner, std::int64_t now_ms, std::int64_t lease_ms) override;
  std::vector<std::string> renew_leases(std::string_view owner, std::int64_t now_ms, std::int64_t lease_ms) override;
  int requeue_expired(std::int64_t now_ms) override;
  int release_runs(std::string_view owner) override;
  FinishRunResult finish_run(std::string_view owner, const RunOutcome& outcome) override;
  std::vector<RunRecord> list_runs(std::string_view job_id) override;
  std::optional<RunRecord> get_run(std::string_view job_id, int run) override;
  std::map<std::string, int> jobs_by_status() override;

  void append_events(const std::vector<EventRecord>& events) override;
  std::vector<EventRecord> list_events(std::string_view job_id, std::int64_t after_seq = 0) override;  // as Store
  void append_series(const std::vector<SeriesChunk>& chunks) override;
  std::vector<SeriesChunk> list_series(std::string_view job_id, int run) override;
  void put_frames(const std::vector<FrameRecord>& frames) override;
  std::vector<FrameRecord> list_frames(std::string_view job_id, int run) override;
  std::optional<FrameRecord> get_frame(const Scope& scope, std::string_view frame_id) override;
  int count_frames(std::string_view job_id, int run) override;

  void put_asset(const AssetRecord& asset, const std::string& data) override;
  std::vector<AssetRecord> list_assets(const Scope& scope) override;
  std::optional<AssetRecord> get_asset(const Scope& scope, std::string_view asset_id) override;
  std::optional<std::string> asset_data(const Scope& scope, std::string_view asset_id) override;
  int count_assets(std::string_view tenant_id) override;
  AssetDeleteResult delete_asset(const Scope& scope, std::string_view asset_id) override;

  void checkpoint() override;

  // --- For tests only -------------------------------------------------------------------------
  /// Write transactions committed, and the ops they held (ops > transactions means batching).
  [[nodiscard]] std::int64_t write_transactions() const;
  [[nodiscard]] std::int64_t write_ops_committed() const;
  /// Ops waiting for the writer.
  [[nodiscard]] std::size_t queued_write_ops() const;
  /// Holds the writer between batches, so that ops submitted meanwhile share the next one.
  void pause_writer();
  void resume_writer();
  /// Runs `inside` in the writer thread inside a write transaction (holding SQLite's write lock).
  void write_for_test(const std::function<void()>& inside);
  /// PRAGMA user_version as read now, and the newest this build knows.
  [[nodiscard]] int schema_version();
  [[nodiscard]] static int latest_schema_version();

 private:
  std::unique_ptr<sqlite::ReaderPool> readers_;
  std::unique_ptr<sqlite::BatchWriter> writer_;
};

}  // namespace veritas::storage
