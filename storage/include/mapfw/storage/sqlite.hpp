#pragma once
// A thin RAII layer over the SQLite C API: a connection, prepared statements
// with typed binds, and IMMEDIATE transactions that roll back unless committed.
// Statements are cached per connection: preparing the same SQL again reuses a
// compiled statement (the coordinator runs the same few statements thousands
// of times a second, and compiling them was a third of its time).
#include <cstdint>
#include <mutex>
#include <functional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace mapfw::storage {

class StatementCache;

class Statement {
 public:
  // Compiled from `sql`, or taken from `cache` when it holds one; a cached
  // statement goes back (reset, bindings cleared) when this object ends.
  Statement(sqlite3* db, std::string_view sql, StatementCache* cache = nullptr);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Binds are 1-based like SQLite's; they return *this to chain.
  Statement& bind(int index, int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<int64_t>(value)); }
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view text);
  Statement& bind_blob(int index, std::string_view bytes);
  Statement& bind_null(int index);
  // Steps once: true while a row is available. Throws on error.
  bool step();
  // Steps a statement that returns no row, then resets it for reuse.
  void run();
  void reset();

  int64_t int64(int column) const;
  double real(int column) const;
  std::string text(int column) const;
  bool is_null(int column) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_;
  StatementCache* cache_;
  std::string sql_;  // the cache key (only when cache_)
};

// Idle compiled statements by SQL text. Several may exist for one text when
// uses nest; each is handed to one Statement at a time.
class StatementCache {
 public:
  ~StatementCache();
  void clear();  // finalises every idle statement
  sqlite3_stmt* take(const std::string& sql);
  void give_back(const std::string& sql, sqlite3_stmt* stmt);

 private:
  std::mutex mutex_;
  std::unordered_map<std::string, std::vector<sqlite3_stmt*>> idle_;
};

class Database {
 public:
  enum class Access { ReadWrite, ReadOnly };
  // ReadWrite: opens (creating) the file and puts it in WAL mode; ReadOnly: opens an existing
  // file for reading only (SQLITE_OPEN_READONLY: any write through it fails). Both with a busy timeout.
  explicit Database(const std::string& path, Access access = Access::ReadWrite);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(std::string_view sql);
  // The file's journal mode as SQLite reports it ("wal", "delete", "memory", ...).
  std::string journal_mode();
  Statement prepare(std::string_view sql) { return Statement(db_, sql, &cache_); }
  int64_t last_insert_id() const;
  int changes() const;
  int64_t total_changes() const;  // rows inserted, updated or deleted since the connection opened
  const std::string& path() const { return path_; }
  sqlite3* handle() { return db_; }
  // Hands the blob in `column` of row `rowid` of `table` to `sink` a chunk at a time: a large
  // value never sits whole in memory.
  void read_blob(const char* table, const char* column, int64_t rowid, const std::function<void(std::string_view)>& sink);

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  StatementCache cache_;
};

// BEGIN ... COMMIT around reads: the statements inside see one snapshot of the file (in WAL
// mode, the last commit when the first of them ran), however the writer moves on meanwhile.
class ReadTransaction {
 public:
  explicit ReadTransaction(Database& db);
  ~ReadTransaction();

 private:
  Database& db_;
};

// BEGIN IMMEDIATE ... COMMIT; the destructor rolls back an uncommitted transaction.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

}  // namespace mapfw::storage
