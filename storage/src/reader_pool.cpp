#include "reader_pool.hpp"

#include <algorithm>

namespace veritas::storage::sqlite {

ReaderPool::ReaderPool(const std::string& path, int connections, int busy_timeout_ms) {
  const int count = std::max(1, connections);
  for (int i = 0; i < count; ++i) {
    connections_.push_back(std::make_unique<Connection>(path, OpenMode::ReadOnly, busy_timeout_ms));
    idle_.push_back(connections_.back().get());
  }
}

Connection* ReaderPool::checkout() {
  std::unique_lock lock(mutex_);
  returned_.wait(lock, [this] { return !idle_.empty(); });
  Connection* connection = idle_.back();
  idle_.pop_back();
  return connection;
}

void ReaderPool::checkin(Connection* connection) {
  {
    const std::lock_guard lock(mutex_);
    idle_.push_back(connection);
  }
  returned_.notify_one();
}

}  // namespace veritas::storage::sqlite
