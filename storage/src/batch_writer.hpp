#pragma once
// The one writer: a thread that owns the read-write connection. Callers hand it write operations
// (closures taking the connection) and block until the transaction holding theirs commits. The
// thread drains everything queued into one BEGIN IMMEDIATE transaction, each op inside its own
// SAVEPOINT: an op that throws is rolled back alone and its exception goes to its caller, the
// others commit. With synchronous=FULL a commit costs an fsync, so batching is what lets many
// workers' frames and events share one.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "sqlite_connection.hpp"

namespace veritas::storage::sqlite {

class BatchWriter {
 public:
  /// `checkpoint_every`: period of PASSIVE checkpoints; zero or less turns them off.
  BatchWriter(std::unique_ptr<Connection> connection, std::chrono::milliseconds checkpoint_every);
  BatchWriter(const BatchWriter&) = delete;
  BatchWriter& operator=(const BatchWriter&) = delete;
  ~BatchWriter();

  /// Runs `op(connection)` inside the next batch's transaction; returns its result once committed
  /// or rethrows what it (or the commit) threw.
  template <class F>
  auto write(F&& op) {
    return submit(std::forward<F>(op), true);
  }

  /// Runs `op(connection)` between transactions (checkpoints need that).
  template <class F>
  auto outside_transaction(F&& op) {
    return submit(std::forward<F>(op), false);
  }

  /// Commits what is queued, stops the thread, makes a final TRUNCATE checkpoint. Idempotent;
  /// writes submitted afterwards throw.
  void stop();

  // For tests: hold the queue so that ops pile up and go out in one batch; counters.
  void pause();
  void resume();
  [[nodiscard]] std::size_t queued() const;
  [[nodiscard]] std::int64_t transactions() const { return transactions_.load(); }
  [[nodiscard]] std::int64_t ops_committed() const { return ops_committed_.load(); }

 private:
  // An op lives on its caller's stack: the caller waits for it, so it outlives the writer's use,
  // and whatever it holds (the closure, an exception) is released by the caller alone.
  struct Op {
    explicit Op(bool transactional) : in_transaction(transactional) {}
    virtual ~Op() = default;
    Op(const Op&) = delete;
    Op& operator=(const Op&) = delete;
    virtual void execute(Connection& connection) = 0;

    /// Writer side: the op's transaction committed (no error) or it failed. The op's last touch.
    void finish(std::exception_ptr failure) {
      const std::lock_guard lock(mutex);
      error = std::move(failure);
      done = true;
      finished.notify_all();  // under the lock: the caller cannot destroy the op before we leave
    }
    /// Caller side.
    void wait() {
      std::unique_lock lock(mutex);
      finished.wait(lock, [this] { return done; });
    }

    bool in_transaction;
    std::mutex mutex;
    std::condition_variable finished;
    bool done = false;
    std::exception_ptr error;
  };

  template <class F, class R>
  struct TypedOp final : Op {
    TypedOp(F&& function, bool transactional) : Op(transactional), fn(std::forward<F>(function)) {}
    void execute(Connection& connection) override {
      if constexpr (std::is_void_v<R>) {
        fn(connection);
      } else {
        result.emplace(fn(connection));
      }
    }

    std::decay_t<F> fn;
    std::optional<std::conditional_t<std::is_void_v<R>, char, R>> result;
  };

  template <class F>
  auto submit(F&& op, bool transactional) {
    using R = std::invoke_result_t<std::decay_t<F>&, Connection&>;
    TypedOp<F, R> typed(std::forward<F>(op), transactional);
    enqueue(&typed);
    typed.wait();
    if (typed.error) std::rethrow_exception(typed.error);
    if constexpr (!std::is_void_v<R>) return R(std::move(*typed.result));
  }

  void enqueue(Op* op);
  void loop();
  void run_batch(const std::vector<Op*>& batch);
  void run_transaction(std::vector<Op*>& ops);

  std::unique_ptr<Connection> connection_;
  std::chrono::milliseconds checkpoint_every_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<Op*> queue_;
  bool paused_ = false;
  bool stopping_ = false;

  std::atomic<std::int64_t> transactions_{0};
  std::atomic<std::int64_t> ops_committed_{0};
  std::thread thread_;
};

}  // namespace veritas::storage::sqlite
