#pragma once
// Readers on their own read-only connections: with WAL a reader sees the last commit and never
// waits for the writer (nor the writer for it). A fixed pool, checked out under a mutex; a caller
// waits only when every connection is busy.
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "sqlite_connection.hpp"

namespace veritas::storage::sqlite {

class ReaderPool {
 public:
  ReaderPool(const std::string& path, int connections, int busy_timeout_ms);

  /// Runs `query(connection)` in one read transaction, so that a read of several statements
  /// sees one snapshot.
  template <class F>
  auto read(F&& query) {
    Lease lease(*this);
    Connection& db = *lease.connection;
    db.prepare("BEGIN").run();
    try {
      if constexpr (std::is_void_v<std::invoke_result_t<F&, Connection&>>) {
        query(db);
        db.prepare("COMMIT").run();
      } else {
        auto result = query(db);
        db.prepare("COMMIT").run();
        return result;
      }
    } catch (...) {
      if (db.in_transaction()) db.exec("ROLLBACK");
      throw;
    }
  }

 private:
  struct Lease {
    explicit Lease(ReaderPool& owner) : pool(owner), connection(owner.checkout()) {}
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() { pool.checkin(connection); }
    ReaderPool& pool;
    Connection* connection;
  };

  Connection* checkout();
  void checkin(Connection* connection);

  std::vector<std::unique_ptr<Connection>> connections_;
  std::mutex mutex_;
  std::condition_variable returned_;
  std::vector<Connection*> idle_;
};

}  // namespace veritas::storage::sqlite
