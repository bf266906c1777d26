#pragma once
// RAII for sqlite3* and sqlite3_stmt*: a Connection owns its handle and a cache of prepared
// statements keyed by their SQL text; a Statement is a checked-out cached statement that is reset
// (and its bindings cleared) when it goes out of scope, so no statement ever keeps a read snapshot
// or a buffer alive past its use. Values only ever travel as bound parameters.
#include <sqlite3.h>

#include <concepts>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace veritas::storage::sqlite {

/// Throws std::runtime_error carrying what was being done and SQLite's own message.
[[noreturn]] void throw_error(sqlite3* db, int rc, std::string_view what);

/// A BLOB parameter; the bytes must outlive the statement's step (they are bound SQLITE_STATIC,
/// which avoids copying 60 KB frames: every caller binds from a record it holds until the op ends).
struct Blob {
  std::string_view bytes;
};

class Connection;

class Statement {
 public:
  /// `in_use` is the cache slot's flag (cleared on destruction); nullptr for a one-off statement.
  Statement(Connection& connection, sqlite3_stmt* stmt, bool* in_use);
  Statement(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& operator=(Statement&&) = delete;
  ~Statement();

  template <std::integral T>
  void bind(int index, T value) { bind_int64(index, static_cast<std::int64_t>(value)); }
  void bind(int index, double value);
  void bind(int index, std::string_view text);  ///< copied by SQLite (the caller's text may be a temporary)
  void bind(int index, const std::string& text) { bind(index, std::string_view(text)); }
  void bind(int index, const char* text) { bind(index, std::string_view(text)); }
  void bind(int index, Blob blob);
  void bind(int index, std::nullptr_t);
  void bind(int index, const std::optional<std::int64_t>& value);
  void bind(int index, const std::optional<std::string_view>& value);

  /// True while a row is available; false when done. Errors throw.
  bool step();
  /// Steps a statement that returns no rows (INSERT/UPDATE/DELETE).
  void run();

  [[nodiscard]] bool is_null(int column) const;
  [[nodiscard]] std::int64_t int64(int column) const;
  [[nodiscard]] int integer(int column) const;
  [[nodiscard]] double real(int column) const;
  [[nodiscard]] std::string text(int column) const;
  [[nodiscard]] std::string blob(int column) const;
  [[nodiscard]] std::optional<std::int64_t> optional_int64(int column) const;

 private:
  void bind_int64(int index, std::int64_t value);
  void check_bind(int rc, int index);

  Connection* connection_;
  sqlite3_stmt* stmt_;
  bool* in_use_;  ///< nullptr: a one-off statement (its cached twin was busy), finalized at the end
};

enum class OpenMode { ReadWrite, ReadOnly };

class Connection {
 public:
  Connection(const std::string& path, OpenMode mode, int busy_timeout_ms);
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection();

  /// A prepared statement with `args` bound to ?1, ?2, ...
  template <class... Args>
  Statement prepare(std::string_view sql, const Args&... args) {
    Statement statement = checkout(sql);
    int index = 0;
    (statement.bind(++index, args), ...);
    return statement;
  }

  /// Runs SQL without parameters (pragmas, migrations, BEGIN/COMMIT). Never give it values.
  void exec(std::string_view sql);
  /// The first column of the first row of a parameterless query (pragmas that answer).
  std::string query_text(std::string_view sql);

  /// PRAGMA wal_checkpoint(PASSIVE) or (TRUNCATE). A checkpoint that readers kept from finishing
  /// (SQLITE_BUSY) is not an error: the next one goes further.
  void wal_checkpoint(bool truncate);

  [[nodiscard]] int changes() const;
  [[nodiscard]] bool in_transaction() const;
  [[nodiscard]] sqlite3* handle() const { return db_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  friend class Statement;
  struct Cached {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;
  };

  Statement checkout(std::string_view sql);
  sqlite3_stmt* compile(std::string_view sql);

  sqlite3* db_ = nullptr;
  std::string path_;
  std::map<std::string, Cached, std::less<>> cache_;
};

}  // namespace veritas::storage::sqlite
