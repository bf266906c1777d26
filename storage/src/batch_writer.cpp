#include "batch_writer.hpp"

#include <stdexcept>
#include <string>

namespace veritas::storage::sqlite {

BatchWriter::BatchWriter(std::unique_ptr<Connection> connection, std::chrono::milliseconds checkpoint_every)
    : connection_(std::move(connection)), checkpoint_every_(checkpoint_every), thread_([this] { loop(); }) {}

BatchWriter::~BatchWriter() { stop(); }

void BatchWriter::stop() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void BatchWriter::pause() {
  const std::lock_guard lock(mutex_);
  paused_ = true;
}

void BatchWriter::resume() {
  {
    const std::lock_guard lock(mutex_);
    paused_ = false;
  }
  wake_.notify_all();
}

std::size_t BatchWriter::queued() const {
  const std::lock_guard lock(mutex_);
  return queue_.size();
}

void BatchWriter::enqueue(Op* op) {
  {
    const std::lock_guard lock(mutex_);
    if (stopping_) throw std::runtime_error("veritas store: the store is closing; write refused");
    queue_.push_back(op);
  }
  wake_.notify_one();
}

void BatchWriter::loop() {
  using Clock = std::chrono::steady_clock;
  const bool periodic = checkpoint_every_.count() > 0;
  auto next_checkpoint = Clock::now() + checkpoint_every_;

  std::unique_lock lock(mutex_);
  for (;;) {
    const auto ready = [this] { return stopping_ || (!paused_ && !queue_.empty()); };
    if (periodic) {
      wake_.wait_until(lock, next_checkpoint, ready);
    } else {
      wake_.wait(lock, ready);
    }
    if (stopping_ && queue_.empty()) break;

    std::vector<Op*> batch;
    if (!paused_ || stopping_) batch.swap(queue_);  // stopping drains even a paused queue
    lock.unlock();

    if (!batch.empty()) run_batch(batch);
    if (periodic && Clock::now() >= next_checkpoint) {
      // PASSIVE never waits for readers; it copies what it can and the WAL is reused from the start.
      try {
        connection_->wal_checkpoint(false);
      } catch (const std::exception&) {
        // Nothing to tell anyone: the next checkpoint (or SQLite's automatic one) goes on.
      }
      next_checkpoint = Clock::now() + checkpoint_every_;
    }
    lock.lock();
  }
  lock.unlock();

  try {
    connection_->wal_checkpoint(true);  // leaves an empty WAL: the .db alone is the whole state
  } catch (const std::exception&) {
    // Closing still releases everything; the WAL is replayed at the next open.
  }
}

void BatchWriter::run_batch(const std::vector<Op*>& batch) {
  // Sorted before anything runs: a finished op may already be gone (its caller returned).
  std::vector<Op*> transactional;
  std::vector<Op*> outside;
  for (Op* op : batch) (op->in_transaction ? transactional : outside).push_back(op);
  if (!transactional.empty()) run_transaction(transactional);

  for (Op* op : outside) {
    std::exception_ptr error;
    try {
      op->execute(*connection_);
    } catch (...) {
      error = std::current_exception();
    }
    op->finish(std::move(error));
  }
}

void BatchWriter::run_transaction(std::vector<Op*>& ops) {
  Connection& db = *connection_;
  // One failure for every op of the batch: each caller gets its own exception object, so that no
  // two threads share (and race to free) one.
  const auto fail_all = [&ops](const std::exception_ptr& error) {
    std::string message = "the batch's transaction failed";
    try {
      std::rethrow_exception(error);
    } catch (const std::exception& failure) {
      message = failure.what();
    } catch (...) {
    }
    for (Op* op : ops) op->finish(std::make_exception_ptr(std::runtime_error(message)));
  };

  try {
    db.prepare("BEGIN IMMEDIATE").run();
  } catch (...) {
    fail_all(std::current_exception());
    return;
  }

  std::vector<std::exception_ptr> errors(ops.size());
  for (std::size_t i = 0; i < ops.size(); ++i) {
    try {
      db.prepare("SAVEPOINT op").run();
      ops[i]->execute(db);
      db.prepare("RELEASE op").run();
    } catch (...) {
      errors[i] = std::current_exception();
      bool rolled_back = false;
      if (db.in_transaction()) {
        try {
          db.prepare("ROLLBACK TO op").run();
          db.prepare("RELEASE op").run();
          rolled_back = true;
        } catch (...) {
        }
      }
      if (!rolled_back) {
        // SQLite itself abandoned the transaction (disk full, I/O error): the ops before this one
        // are gone with it, and so is the batch.
        if (db.in_transaction()) {
          try {
            db.exec("ROLLBACK");
          } catch (...) {
          }
        }
        fail_all(errors[i]);
        return;
      }
    }
  }

  try {
    db.prepare("COMMIT").run();
  } catch (...) {
    const std::exception_ptr error = std::current_exception();
    if (db.in_transaction()) {
      try {
        db.exec("ROLLBACK");
      } catch (...) {
      }
    }
    fail_all(error);
    return;
  }

  transactions_.fetch_add(1);
  for (std::size_t i = 0; i < ops.size(); ++i) {
    if (!errors[i]) ops_committed_.fetch_add(1);
    ops[i]->finish(std::move(errors[i]));  // moved: the caller becomes the error's only owner
  }
}

}  // namespace veritas::storage::sqlite
