#include "sqlite_connection.hpp"

#include <stdexcept>
#include <utility>

namespace veritas::storage::sqlite {
namespace {

// SQLITE_TRANSIENT is a C-style cast in sqlite3.h; this is the same value without one.
const auto kTransient = reinterpret_cast<sqlite3_destructor_type>(-1);
// SQLITE_STATIC, likewise: the bytes stay the caller's and must outlive the step.
constexpr sqlite3_destructor_type kStatic = nullptr;

std::string short_sql(std::string_view sql) {
  constexpr std::size_t kMaxChars = 80;
  std::string text(sql.substr(0, kMaxChars));
  if (sql.size() > kMaxChars) text += "...";
  return text;
}

}  // namespace

void throw_error(sqlite3* db, int rc, std::string_view what) {
  std::string message = "sqlite: ";
  message += what;
  message += ": ";
  message += db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  message += " (code " + std::to_string(rc) + ")";
  throw std::runtime_error(message);
}

// --- Statement -----------------------------------------------------------------------------------

Statement::Statement(Connection& connection, sqlite3_stmt* stmt, bool* in_use)
    : connection_(&connection), stmt_(stmt), in_use_(in_use) {}

Statement::Statement(Statement&& other) noexcept
    : connection_(other.connection_), stmt_(std::exchange(other.stmt_, nullptr)), in_use_(other.in_use_) {}

Statement::~Statement() {
  if (stmt_ == nullptr) return;
  if (in_use_ == nullptr) {
    sqlite3_finalize(stmt_);
    return;
  }
  // Reset ends the statement's read of the database; clearing drops references to the caller's
  // buffers (Blob binds are SQLITE_STATIC).
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  *in_use_ = false;
}

void Statement::check_bind(int rc, int index) {
  if (rc != SQLITE_OK) {
    throw_error(connection_->handle(), rc,
                "binding parameter " + std::to_string(index) + " of '" + short_sql(sqlite3_sql(stmt_)) + "'");
  }
}

void Statement::bind_int64(int index, std::int64_t value) {
  check_bind(sqlite3_bind_int64(stmt_, index, value), index);
}
void Statement::bind(int index, double value) { check_bind(sqlite3_bind_double(stmt_, index, value), index); }
void Statement::bind(int index, std::string_view text) {
  check_bind(sqlite3_bind_text64(stmt_, index, text.data(), text.size(), kTransient, SQLITE_UTF8), index);
}
void Statement::bind(int index, Blob blob) {
  // A zero-length blob with a null pointer would bind NULL; "" keeps it an empty BLOB.
  const char* bytes = blob.bytes.empty() ? "" : blob.bytes.data();
  check_bind(sqlite3_bind_blob64(stmt_, index, bytes, blob.bytes.size(), kStatic), index);
}
void Statement::bind(int index, std::nullptr_t) { check_bind(sqlite3_bind_null(stmt_, index), index); }
void Statement::bind(int index, const std::optional<std::int64_t>& value) {
  if (value) {
    bind_int64(index, *value);
  } else {
    bind(index, nullptr);
  }
}
void Statement::bind(int index, const std::optional<std::string_view>& value) {
  if (value) {
    bind(index, *value);
  } else {
    bind(index, nullptr);
  }
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  throw_error(connection_->handle(), rc, "running '" + short_sql(sqlite3_sql(stmt_)) + "'");
}

void Statement::run() {
  while (step()) {
  }
}

bool Statement::is_null(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }
std::int64_t Statement::int64(int column) const { return sqlite3_column_int64(stmt_, column); }
int Statement::integer(int column) const { return sqlite3_column_int(stmt_, column); }
double Statement::real(int column) const { return sqlite3_column_double(stmt_, column); }

std::string Statement::text(int column) const {
  const unsigned char* chars = sqlite3_column_text(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);  // after the text call, as SQLite asks
  if (chars == nullptr) return {};
  return {reinterpret_cast<const char*>(chars), static_cast<std::size_t>(size)};
}

std::string Statement::blob(int column) const {
  const void* bytes = sqlite3_column_blob(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  if (bytes == nullptr) return {};
  return {static_cast<const char*>(bytes), static_cast<std::size_t>(size)};
}

std::optional<std::int64_t> Statement::optional_int64(int column) const {
  if (is_null(column)) return std::nullopt;
  return int64(column);
}

// --- Connection ----------------------------------------------------------------------------------

Connection::Connection(const std::string& path, OpenMode mode, int busy_timeout_ms) : path_(path) {
  // NOMUTEX: a connection is only ever used by one thread at a time (the writer, or a reader
  // that checked it out), so SQLite's per-connection mutex is pure overhead.
  const int flags = (mode == OpenMode::ReadOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) |
                    SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    std::string message = "sqlite: opening " + path + ": " + (db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc));
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw std::runtime_error(message);
  }
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, busy_timeout_ms);
}

Connection::~Connection() {
  for (auto& [sql, cached] : cache_) sqlite3_finalize(cached.stmt);
  cache_.clear();
  sqlite3_close_v2(db_);
}

sqlite3_stmt* Connection::compile(std::string_view sql) {
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v3(db_, sql.data(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT, &stmt,
                                    nullptr);
  if (rc != SQLITE_OK) throw_error(db_, rc, "preparing '" + short_sql(sql) + "'");
  return stmt;
}

Statement Connection::checkout(std::string_view sql) {
  auto found = cache_.find(sql);
  if (found == cache_.end()) {
    found = cache_.emplace(std::string(sql), Cached{compile(sql), false}).first;
  }
  Cached& cached = found->second;
  if (cached.in_use) {
    // The same SQL is still stepping further up the stack (a loop over its rows): a one-off copy.
    return {*this, compile(sql), nullptr};
  }
  cached.in_use = true;
  return {*this, cached.stmt, &cached.in_use};
}

void Connection::exec(std::string_view sql) {
  const std::string text(sql);  // sqlite3_exec wants a terminated string
  char* error = nullptr;
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &error);
  if (rc != SQLITE_OK) {
    const std::string message = error != nullptr ? error : sqlite3_errstr(rc);
    sqlite3_free(error);
    throw std::runtime_error("sqlite: running '" + short_sql(sql) + "': " + message + " (code " + std::to_string(rc) +
                             ")");
  }
}

std::string Connection::query_text(std::string_view sql) {
  Statement statement = checkout(sql);
  return statement.step() ? statement.text(0) : std::string();
}

void Connection::wal_checkpoint(bool truncate) {
  const int mode = truncate ? SQLITE_CHECKPOINT_TRUNCATE : SQLITE_CHECKPOINT_PASSIVE;
  const int rc = sqlite3_wal_checkpoint_v2(db_, nullptr, mode, nullptr, nullptr);
  if (rc != SQLITE_OK && rc != SQLITE_BUSY) throw_error(db_, rc, truncate ? "checkpoint (truncate)" : "checkpoint");
}

int Connection::changes() const { return sqlite3_changes(db_); }
bool Connection::in_transaction() const { return sqlite3_get_autocommit(db_) == 0; }

}  // namespace veritas::storage::sqlite
