#include "dispatcher.hpp"

#include "crypto.hpp"
#include "logger.hpp"
#include "stored_study.hpp"
#include "stream_message.hpp"

#include "veritas/api/params_document.hpp"

#include <chrono>
#include <filesystem>

namespace veritas::server {

using nlohmann::json;

namespace {
std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

Message make_message(std::string s) { return std::make_shared<const std::string>(std::move(s)); }

std::string job_finished_message(const std::string& status) {
  return stream_message_text(json{{"type", "job_finished"}, {"status", status}});
}
}  // namespace

Dispatcher::Dispatcher(const ServerOptions& options, storage::Store& store, StreamHub& hub, Metrics& metrics,
                       AssetFiles& assets)
    : options_(options), store_(store), hub_(hub), metrics_(metrics), assets_(assets), owner_("server-" + random_hex(8)) {
  WorkerPoolOptions po;
  po.worker_executable = options.worker_executable;
  po.workers = options.workers;
  po.memory_limit_bytes = options.worker_memory_mb << 20;
  po.nice_increment = options.worker_nice;
  po.run_wall_limit_s = options.run_wall_limit_s;
  po.test_hooks = options.test_hooks;
  WorkerEvents events;
  events.on_message = [this](const std::string& job, int run, std::string_view type, const std::string& line) {
    on_message(job, run, type, line);
  };
  events.on_exit = [this](const std::string& job, int run, const RunExit& exit) {
    enqueue(Record{Record::Kind::Exit, job, run, "", "", exit});
  };
  events.on_idle = [this] { wake(); };
  // An api node (--role api) has no workers and claims nothing: runs wait for a worker node.
  if (options.runs_workers()) pool_ = std::make_unique<WorkerPool>(po, events);
}

Dispatcher::~Dispatcher() { drain_and_stop(); }

void Dispatcher::start() {
  if (!pool_) return;
  const int taken = store_.requeue_expired(now_ms());
  if (taken > 0) Logger::info("took back runs whose lease expired", {{"runs", taken}});
  for (const std::string& job : store_.jobs_to_finish()) finalize_job(job);
  recorder_ = std::thread([this] { record_loop(); });
  pool_->start();
  thread_ = std::thread([this] { loop(); });
}

void Dispatcher::wake() {
  {
    std::lock_guard lock(mutex_);
    woken_ = true;
  }
  wake_.notify_one();
}

int Dispatcher::live_workers() const { return pool_ ? pool_->live_workers() : 0; }
int Dispatcher::busy_workers() const { return pool_ ? pool_->live_workers() - pool_->idle_workers() : 0; }
std::uint64_t Dispatcher::worker_restarts() const { return pool_ ? pool_->restarts() : 0; }

void Dispatcher::loop() {
  using namespace std::chrono;
  const auto renew_every = duration<double>(options_.lease_s / 3.0);
  auto next_renew = steady_clock::now();
  while (!stopping_) {
    if (!draining_) claim_while_idle();
    if (steady_clock::now() >= next_renew) {
      next_renew = steady_clock::now() + duration_cast<steady_clock::duration>(renew_every);
      const auto lease_ms = static_cast<std::int64_t>(options_.lease_s * 1000);
      try {
        for (const std::string& job : store_.renew_leases(owner_, now_ms(), lease_ms)) cancel_running(job);
        if (const int n = store_.requeue_expired(now_ms()); n > 0) Logger::info("took back runs whose lease expired", {{"runs", n}});
        for (const std::string& job : store_.jobs_to_finish()) finalize_job(job);
      } catch (const std::exception& e) {
        Logger::error("lease renewal failed", {{"error", e.what()}});
      }
    }
    std::unique_lock lock(mutex_);
    wake_.wait_for(lock, std::min(duration<double>(0.5), renew_every), [this] { return woken_ || stopping_; });
    woken_ = false;
  }
}

std::string Dispatcher::request_line(const storage::RunClaim& claim) {
  const json spec = json::parse(claim.spec_json);
  api::RunParams params;
  try {
    params = api::parse_params(spec.value("params", json::object()));
  } catch (const std::exception&) {
  }
  json assets = json::object();
  const storage::Scope scope = storage::Scope::tenant(claim.tenant_id);
  for (const std::string& id : asset_ids_of(spec))
    if (auto p = assets_.path(scope, id)) assets[id] = *p;
  json request = {{"type", "run"},
                  {"job_id", claim.job_id},
                  {"run", claim.run},
                  {"user_index", claim.user_index},
                  {"repetition", claim.repetition},
                  {"spec", spec},
                  {"assets", assets},
                  {"stream_every_n_steps", params.stream.every_n_steps},
                  {"record_every_n_steps", params.record.timeseries_every_n_steps},
                  {"test_hook", options_.test_hooks ? claim.test_hook : ""}};
  return request.dump();
}

void Dispatcher::claim_while_idle() {
  while (!draining_ && pool_->idle_workers() > 0) {
    if (pending_) {
      // A claimed run that found no worker last time (one died in between) goes first.
      if (!pool_->submit(*pending_)) return;
      pending_.reset();
      continue;
    }
    {
      // Back-pressure: a run whose worker is done stays claimed until the recorder stored it. A
      // node whose store writes lag behind its workers would otherwise hoard leases that other
      // nodes could be running, and lose them all if it died (measured: 32 runs at a kill -9).
      std::lock_guard lock(mutex_);
      if (static_cast<int>(active_.size()) >= 2 * options_.workers) return;
    }
    std::optional<storage::RunClaim> claim;
    try {
      claim = store_.claim_run(owner_, now_ms(), static_cast<std::int64_t>(options_.lease_s * 1000));
    } catch (const std::exception& e) {
      Logger::error("claiming a run failed", {{"error", e.what()}});
      return;
    }
    if (!claim) return;
    RunRequest request{claim->job_id, claim->run, request_line(*claim)};
    {
      std::lock_guard lock(mutex_);
      active_[{claim->job_id, claim->run}] = ActiveRun{*claim, 0, false};
    }
    Logger::info("run started", {{"job", claim->job_id}, {"run", claim->run}, {"attempt", claim->attempt}});
    if (!pool_->submit(request)) {
      pending_ = std::move(request);  // its lease is renewed meanwhile like any other
      return;
    }
  }
}

void Dispatcher::cancel_running(const std::string& job_id) {
  std::vector<int> runs;
  {
    std::lock_guard lock(mutex_);
    for (auto& [key, a] : active_)
      if (key.first == job_id && !a.cancel) {
        a.cancel = true;
        runs.push_back(key.second);
      }
  }
  if (pool_)
    for (int r : runs) pool_->stop_run(job_id, r);
}

void Dispatcher::on_message(const std::string& job_id, int run, std::string_view type, const std::string& line) {
  try {
    if (type == "step") {
      // {"type":"step","run":K,"step":N,...}: the step number without parsing the whole line.
      const auto at = line.find("\"step\":");
      const long step = at == std::string::npos ? 0 : std::atol(line.c_str() + at + 7);
      long delta = 0;
      {
        std::lock_guard lock(mutex_);
        const auto it = active_.find({job_id, run});
        if (it != active_.end()) {
          delta = std::max(0L, step - it->second.last_step);
          it->second.last_step = step;
        }
      }
      if (delta > 0) metrics_.add_sim_steps(static_cast<std::uint64_t>(delta));
      hub_.publish_step(job_id, run, step, make_message(line));
      if (bus_) bus_->publish_step(job_id, run, step, line);  // dropped, not waited for, when it cannot go
    } else if (type == "task") {
      enqueue(Record{Record::Kind::Event, job_id, run, std::string(type), line, {}});
    } else if (type == "frame") {
      int attempt = 1;
      {
        std::lock_guard lock(mutex_);
        if (const auto it = active_.find({job_id, run}); it != active_.end()) attempt = it->second.claim.attempt;
      }
      Record r{Record::Kind::Frame, job_id, run, std::string(type), line, {}};
      r.attempt = attempt;
      enqueue(std::move(r));
    } else if (type == "series") {
      enqueue(Record{Record::Kind::Series, job_id, run, std::string(type), line, {}});
    }
  } catch (const std::exception& e) {
    Logger::error("storing a worker message failed", {{"job", job_id}, {"run", run}, {"type", std::string(type)}, {"error", e.what()}});
  }
}

void Dispatcher::enqueue(Record record) {
  {
    std::lock_guard lock(record_mutex_);
    records_.push_back(std::move(record));
  }
  record_wake_.notify_one();
}

void Dispatcher::record_loop() {
  std::unique_lock lock(record_mutex_);
  while (true) {
    record_wake_.wait(lock, [this] { return record_stop_ || !records_.empty(); });
    if (records_.empty() && record_stop_) return;
    std::vector<Record> batch;
    batch.swap(records_);
    lock.unlock();
    record_batch(batch);
    lock.lock();
  }
}

void Dispatcher::record_batch(std::vector<Record>& batch) {
  for (std::size_t i = 0; i < batch.size();) {
    Record& r = batch[i];
    try {
      if (r.kind == Record::Kind::Exit) {
        on_exit(r.job_id, r.run, r.exit);
        ++i;
        continue;
      }
      // Consecutive records of one kind and job: one store call.
      std::size_t end = i + 1;
      while (end < batch.size() && batch[end].kind == r.kind && batch[end].job_id == r.job_id) ++end;
      if (r.kind == Record::Kind::Event) {
        std::vector<storage::EventRecord> events;
        std::vector<Message> messages;
        for (std::size_t k = i; k < end; ++k) {
          events.push_back({0, batch[k].job_id, batch[k].run, batch[k].type, batch[k].line});
          messages.push_back(make_message(batch[k].line));
        }
        hub_.publish_lifecycle(r.job_id, messages, [&] { store_.append_events(events); });
      } else if (r.kind == Record::Kind::Frame) {
        // The PNG goes to the frames table; the stream (and its replay for late joiners) gets the
        // CONTRACT §3 frame message that points at it.
        std::vector<storage::FrameRecord> frames;
        std::vector<storage::EventRecord> events;
        std::vector<Message> messages;
        for (std::size_t k = i; k < end; ++k) {
          const json j = json::parse(batch[k].line);
          const int index = j.at("index").get<int>();
          if (index >= options_.max_frames_per_run) continue;  // the job's limit was checked at submission: a guard
          storage::FrameRecord f;
          f.job_id = batch[k].job_id;
          f.run = batch[k].run;
          f.id = f.job_id + "-r" + std::to_string(f.run) + (batch[k].attempt > 1 ? "-a" + std::to_string(batch[k].attempt) : std::string()) + "-f" +
                 std::to_string(index);
          f.t_s = j.at("t").get<double>();
          f.eye = j.at("eye").get<std::string>();
          f.filtered = true;
          f.width = j.at("width").get<int>();
          f.height = j.at("height").get<int>();
          f.png = base64_decode(j.at("png").get<std::string>());
          const std::string message = stream_message_text(json{{"type", "frame"}, {"run", f.run}, {"frame_id", f.id}, {"t", f.t_s}, {"eye", f.eye},
                                                               {"url", "/api/v1/frames/" + f.id}});
          events.push_back({0, f.job_id, f.run, "frame", message});
          messages.push_back(make_message(message));
          frames.push_back(std::move(f));
        }
        hub_.publish_lifecycle(r.job_id, messages, [&] {
          store_.put_frames(frames);
          store_.append_events(events);
        });
      } else {
        std::vector<storage::SeriesChunk> chunks;
        for (std::size_t k = i; k < end; ++k) {
          const json j = json::parse(batch[k].line);
          std::string data = j.at("data").get<std::string>();
          if (j.value("encoding", "") == "base64") data = base64_decode(data);  // the pipe carries text; the store keeps bytes
          chunks.push_back({batch[k].job_id, batch[k].run, j.at("chunk").get<int>(), std::move(data)});
        }
        store_.append_series(chunks);
      }
      i = end;
    } catch (const std::exception& e) {
      Logger::error("storing a worker message failed", {{"job", r.job_id}, {"run", r.run}, {"type", r.type}, {"error", e.what()}});
      ++i;
    }
  }
}

void Dispatcher::on_exit(const std::string& job_id, int run, const RunExit& exit) {
  bool cancel = false;
  long last_step = 0;
  {
    std::lock_guard lock(mutex_);
    const auto it = active_.find({job_id, run});
    if (it != active_.end()) {
      cancel = it->second.cancel;
      last_step = it->second.last_step;
      active_.erase(it);
    }
  }
  if (exit.kind == RunExit::Kind::Cancelled && !cancel) {
    // Stopped for a shutdown: the run goes back to the queue (release_runs at the end of draining).
    wake();
    return;
  }
  storage::RunOutcome o;
  o.job_id = job_id;
  o.run = run;
  o.finished_ms = now_ms();
  json run_finished;
  try {
    if (exit.kind == RunExit::Kind::Done) {
      const json done = json::parse(exit.done_line);
      o.status = storage::RunStatus::Finished;
      o.outcome = done.value("outcome", "failure");
      o.duration_s = done.value("duration_s", 0.0);
      o.failure_json = done.contains("failure") ? done["failure"].dump() : "null";
      o.result_json = done.at("result").dump();
      o.document_json = done.at("document").dump();
      run_finished = done.contains("run_finished") ? done["run_finished"]
                                                    : json{{"type", "run_finished"}, {"run", run}, {"outcome", o.outcome},
                                                           {"duration_s", o.duration_s}, {"failure", done.value("failure", json())}};
      if (const auto steps = done["result"].find("steps"); steps != done["result"].end() && steps->is_number_integer())
        metrics_.add_sim_steps(static_cast<std::uint64_t>(std::max(0L, steps->get<long>() - last_step)));
    } else {
      std::string reason = "error";
      switch (exit.kind) {
        case RunExit::Kind::Cancelled: reason = "cancelled"; break;
        case RunExit::Kind::Crashed: reason = "worker_crashed"; break;
        case RunExit::Kind::MemoryExceeded: reason = "memory_bound_exceeded"; break;
        case RunExit::Kind::TimeExceeded: reason = "time_bound_exceeded"; break;
        default: break;
      }
      o.status = exit.kind == RunExit::Kind::Cancelled ? storage::RunStatus::Cancelled : storage::RunStatus::Failed;
      o.outcome = "failure";
      const json failure = {{"reason", reason}, {"message", exit.reason}};
      o.failure_json = failure.dump();
      run_finished = {{"type", "run_finished"}, {"run", run}, {"outcome", "failure"}, {"duration_s", 0.0}, {"failure", failure}};
      Logger::warn("run ended without a result", {{"job", job_id}, {"run", run}, {"reason", reason}, {"detail", exit.reason}});
    }
  } catch (const std::exception& e) {
    o.status = storage::RunStatus::Failed;
    o.outcome = "failure";
    const json failure = {{"reason", "internal_error"}, {"message", std::string("unreadable worker result: ") + e.what()}};
    o.failure_json = failure.dump();
    o.result_json.clear();
    o.document_json.clear();
    run_finished = {{"type", "run_finished"}, {"run", run}, {"outcome", "failure"}, {"duration_s", 0.0}, {"failure", failure}};
  }
  o.run_finished_event_json = stream_message_text(run_finished);
  storage::FinishRunResult stored;
  struct LeaseLost {};
  // A database restarting under the finish is waited for: giving up would leave the run under a
  // lease this node goes on renewing, so no one would run it again. Trying again is safe: a finish
  // that did land (its COMMIT cut short) leaves no lease, and the next try stores nothing.
  for (int attempt = 1, pause_ms = 100;; ++attempt) {
    try {
      hub_.publish_lifecycle(job_id, make_message(o.run_finished_event_json), [&] {
        stored = store_.finish_run(owner_, o);
        if (!stored.stored) throw LeaseLost{};
      });
      break;
    } catch (const LeaseLost&) {
      Logger::warn("run result not stored", {{"job", job_id}, {"run", run}, {"error", "lease lost"}});
      break;
    } catch (const std::exception& e) {
      if (attempt >= 10) {
        Logger::error("run result not stored", {{"job", job_id}, {"run", run}, {"error", e.what()}});
        break;
      }
      Logger::warn("storing a run result failed; trying again", {{"job", job_id}, {"run", run}, {"error", e.what()}});
      std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
      pause_ms = std::min(2 * pause_ms, 2000);
    }
  }
  if (stored.stored) {
    metrics_.add_runs_finished(1);
    Logger::info("run finished", {{"job", job_id}, {"run", run}, {"outcome", o.outcome}, {"status", std::string(storage::run_status_name(o.status))}});
  }
  if (stored.job_complete) finalize_job(job_id);
  wake();
}

void Dispatcher::finalize_job(const std::string& job_id) {
  // The recorder (last run stored) and the loop (jobs_to_finish) may both get here: once only.
  std::lock_guard once(finalize_mutex_);
  const auto job = store_.get_job(storage::Scope::admin(), job_id);
  if (!job || storage::is_terminal(job->status)) return;
  const auto runs = store_.list_runs(job_id);
  storage::JobStatus status = storage::JobStatus::Succeeded;
  std::string error;
  json summary;
  if (job->cancel_requested) {
    status = storage::JobStatus::Cancelled;
  }
  try {
    const StoredStudy study = load_stored_study(*job, runs, assets_.resolver(storage::Scope::tenant(job->tenant_id)));
    int with_result = 0, unstable = 0;
    for (const auto& u : study.result.users)
      for (const auto& r : u.runs) {
        ++with_result;
        if (r.end_reason == "physics_instability") ++unstable;
      }
    if (status != storage::JobStatus::Cancelled) {
      if (with_result == 0) {
        status = storage::JobStatus::Failed;
        error = study.failed_runs.empty() ? "no run produced a result"
                                          : "no run produced a result; run " + study.failed_runs[0]["run"].dump() + ": " +
                                                study.failed_runs[0]["failure"].value("message", std::string("failed"));
      } else if (unstable == with_result && study.runs_without_result == 0) {
        status = storage::JobStatus::Failed;
        error = "physics instability in every run";
      }
    }
    summary = stored_summary(study, job_id, std::string(storage::job_status_name(status)));
  } catch (const std::exception& e) {
    status = storage::JobStatus::Failed;
    error = std::string("the results could not be summarised: ") + e.what();
  }
  const std::string status_name(storage::job_status_name(status));
  const std::string message = job_finished_message(status_name);
  try {
    hub_.publish_job_finished(job_id, make_message(message), [&] {
      store_.finish_job(job_id, status, summary.is_null() ? "" : summary.dump(), error, now_ms(), message);
    });
    Logger::info("job finished", {{"job", job_id}, {"status", status_name}});
  } catch (const std::exception& e) {
    Logger::error("finishing a job failed", {{"job", job_id}, {"error", e.what()}});
  }
}

void Dispatcher::drain_and_stop() {
  if (stopping_.exchange(true)) return;
  draining_ = true;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (pool_) {
    pool_->stop_all();
    if (!pool_->wait_idle(options_.drain_timeout_s)) Logger::warn("runs did not reach a step boundary in time");
    pool_->shutdown();  // no more worker events after this
  }
  {
    std::lock_guard lock(record_mutex_);
    record_stop_ = true;
  }
  record_wake_.notify_all();
  if (recorder_.joinable()) recorder_.join();  // every finished run stored before the others go back
  if (pool_) {
    const int released = store_.release_runs(owner_);
    if (released > 0) Logger::info("gave running runs back to the queue", {{"runs", released}});
  }
}

}  // namespace veritas::server
