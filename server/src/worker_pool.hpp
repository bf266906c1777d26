#pragma once
// The simulation workers: veritas-worker processes (one run at a time each, docs/workers.md),
// started, fed and supervised by one thread. A worker that dies is replaced at once; its run ends
// Crashed (or MemoryExceeded); a run over its wall-clock bound is killed (TimeExceeded). Callbacks
// come from the supervisor thread, never under the pool's lock, so they may call back into the
// pool (submit from on_idle); they must not call shutdown().
#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace veritas::server {

struct WorkerPoolOptions {
  std::string worker_executable;                 // path to veritas-worker
  int workers = 2;
  std::size_t memory_limit_bytes = 2ull << 30;   // RLIMIT_AS of each worker (0 = none)
  int nice_increment = 10;                       // added to the server's niceness in each worker (0..19)
  double run_wall_limit_s = 600;                 // a run longer than this (wall clock) is killed
  bool test_hooks = false;                       // passes --test-hooks to workers
};

struct RunRequest {
  std::string job_id;
  int run = 0;
  std::string request_line;  // the JSON request without newline
};

struct RunExit {
  enum class Kind { Done, Cancelled, Error, Crashed, MemoryExceeded, TimeExceeded } kind = Kind::Done;
  std::string done_line;  // the worker's "done" line (Done, Cancelled) / "error" line (Error), verbatim
  std::string reason;     // for people: "worker killed by signal 6 (SIGABRT)", "memory bound of 2048 MiB exceeded", ...
};

struct WorkerEvents {
  /// step, task, series lines verbatim
  std::function<void(const std::string& job_id, int run, std::string_view type, const std::string& line)> on_message;
  /// exactly once per accepted request
  std::function<void(const std::string& job_id, int run, const RunExit& exit)> on_exit;
  /// a worker became free (the dispatcher then claims the next run)
  std::function<void()> on_idle;
};

class WorkerPool {
 public:
  WorkerPool(WorkerPoolOptions options, WorkerEvents events);
  ~WorkerPool();  // shutdown()
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void start();                                       // spawns the workers and the supervisor thread
  bool submit(RunRequest request);                    // false when no worker is idle
  int idle_workers() const;                           // started, ready and without a run
  int live_workers() const;                           // processes running (starting, idle or busy)
  void stop_run(const std::string& job_id, int run);  // ends at the next step (exit Cancelled)
  void stop_all();                                    // every running run to its next step boundary
  bool wait_idle(double timeout_s);                   // every accepted run has had its on_exit (or timed out)
  void shutdown();                                    // stops runs, closes stdin, waits, SIGKILL after 5 s; joins
  std::uint64_t restarts() const;                     // workers replaced after dying

 private:
  struct Worker;
  using Callbacks = std::vector<std::function<void()>>;

  void supervise();
  void spawn(Worker& w);
  void signal_stop(Worker& w);
  void wake();
  void flush_input(Worker& w);
  void read_output(Worker& w, Callbacks& out);
  void handle_line(Worker& w, std::string line, Callbacks& out);
  void reap(Worker& w, Callbacks& out);
  void finish_run(Worker& w, RunExit exit, Callbacks& out);

  WorkerPoolOptions options_;
  WorkerEvents events_;
  std::vector<std::string> argv_;  // built once: nothing is allocated between fork and exec

  mutable std::mutex mutex_;
  std::condition_variable all_done_;
  std::vector<std::unique_ptr<Worker>> workers_;
  int wake_read_ = -1, wake_write_ = -1;
  bool started_ = false, spawned_ = false, stopping_ = false;
  std::chrono::steady_clock::time_point kill_at_;  // shutdown: SIGKILL whoever is still there
  int outstanding_ = 0;  // accepted requests whose on_exit has not returned yet
  std::uint64_t restarts_ = 0;
  std::thread supervisor_;
};

}  // namespace veritas::server
