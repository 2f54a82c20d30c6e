#include "mapfw/storage/sqlite.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace mapfw::storage {
namespace {

// SQLite's message plus the system's reason for an I/O failure: "disk I/O error" alone does
// not say that the disk is full ("No space left on device") or a size limit was hit.
std::string describe(sqlite3* db, const std::string& message) {
  const int extended = sqlite3_extended_errcode(db), code = extended & 0xff, err = sqlite3_system_errno(db);
  if (err != 0 && (code == SQLITE_IOERR || code == SQLITE_FULL || code == SQLITE_CANTOPEN))
    return message + " (" + std::strerror(err) + ")";
  if (extended == SQLITE_IOERR_WRITE || extended == SQLITE_IOERR_FSYNC || extended == SQLITE_IOERR_TRUNCATE)
    return message + " (writing the database file failed: is its disk full, or a file size limit reached?)";
  return message;
}

[[noreturn]] void fail(sqlite3* db, const std::string& what) {
  throw std::runtime_error("sqlite: " + what + ": " + (db ? describe(db, sqlite3_errmsg(db)) : "out of memory"));
}

}  // namespace

Statement::Statement(sqlite3* db, std::string_view sql, StatementCache* cache)
    : db_(db), stmt_(nullptr), cache_(cache) {
  if (cache_) {
    sql_ = std::string(sql);
    stmt_ = cache_->take(sql_);
    if (stmt_) return;
  }
  if (sqlite3_prepare_v3(db, sql.data(), static_cast<int>(sql.size()), cache_ ? SQLITE_PREPARE_PERSISTENT : 0, &stmt_,
                         nullptr) != SQLITE_OK) {
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
    fail(db, "prepare '" + std::string(sql.substr(0, 80)) + "'");
  }
}
Statement::~Statement() {
  if (!stmt_) return;
  if (!cache_) {
    sqlite3_finalize(stmt_);
    return;
  }
  // Reset before it idles: a statement left mid-result would hold a read snapshot.
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  cache_->give_back(sql_, stmt_);
}
Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(other.stmt_), cache_(other.cache_), sql_(std::move(other.sql_)) {
  other.stmt_ = nullptr;
}

StatementCache::~StatementCache() { clear(); }
void StatementCache::clear() {
  std::lock_guard lock(mutex_);
  for (auto& [sql, stmts] : idle_)
    for (sqlite3_stmt* s : stmts) sqlite3_finalize(s);
  idle_.clear();
}
sqlite3_stmt* StatementCache::take(const std::string& sql) {
  std::lock_guard lock(mutex_);
  const auto it = idle_.find(sql);
  if (it == idle_.end() || it->second.empty()) return nullptr;
  sqlite3_stmt* s = it->second.back();
  it->second.pop_back();
  return s;
}
void StatementCache::give_back(const std::string& sql, sqlite3_stmt* stmt) {
  std::lock_guard lock(mutex_);
  idle_[sql].push_back(stmt);
}

Statement& Statement::bind(int index, int64_t value) {
  if (sqlite3_bind_int64(stmt_, index, value) != SQLITE_OK) fail(db_, "bind");
  return *this;
}
Statement& Statement::bind(int index, double value) {
  if (sqlite3_bind_double(stmt_, index, value) != SQLITE_OK) fail(db_, "bind");
  return *this;
}
Statement& Statement::bind(int index, std::string_view text) {
  if (sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT) != SQLITE_OK)
    fail(db_, "bind");
  return *this;
}
Statement& Statement::bind_blob(int index, std::string_view bytes) {
  if (sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT) != SQLITE_OK) fail(db_, "bind");
  return *this;
}
Statement& Statement::bind_null(int index) {
  if (sqlite3_bind_null(stmt_, index) != SQLITE_OK) fail(db_, "bind");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const std::string sql = sqlite3_sql(stmt_) ? sqlite3_sql(stmt_) : "";
  sqlite3_reset(stmt_);
  fail(db_, "step '" + sql.substr(0, 80) + "'");
}
void Statement::run() {
  step();
  reset();
}
void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

int64_t Statement::int64(int column) const { return sqlite3_column_int64(stmt_, column); }
double Statement::real(int column) const { return sqlite3_column_double(stmt_, column); }
std::string Statement::text(int column) const {
  const void* data = sqlite3_column_blob(stmt_, column);
  const int size = sqlite3_column_bytes(stmt_, column);
  return data ? std::string(static_cast<const char*>(data), static_cast<size_t>(size)) : std::string();
}
bool Statement::is_null(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }

Database::Database(const std::string& path, Access access) : path_(path) {
  const int flags = (access == Access::ReadOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) |
                    SQLITE_OPEN_FULLMUTEX;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw std::runtime_error("sqlite: cannot open " + path + ": " + message);
  }
  sqlite3_busy_timeout(db_, 5000);
  if (access == Access::ReadOnly) return;  // the journal mode is the file's, set by its writer
  // WAL: readers never block the writer. synchronous=NORMAL keeps every
  // committed transaction across a process kill (SIGKILL); only a power loss
  // can drop the last commits, which a re-run shard then redoes.
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=NORMAL");
  exec("PRAGMA foreign_keys=ON");
}
Database::~Database() {
  cache_.clear();  // a connection closes only once its statements are finalised
  sqlite3_close(db_);
}

void Database::exec(std::string_view sql) {
  char* error = nullptr;
  const std::string owned(sql);
  if (sqlite3_exec(db_, owned.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = describe(db_, error ? error : "unknown error");
    sqlite3_free(error);
    throw std::runtime_error("sqlite: " + owned.substr(0, 80) + ": " + message);
  }
}
std::string Database::journal_mode() {
  auto st = prepare("PRAGMA journal_mode");
  st.step();
  return st.text(0);
}

int64_t Database::last_insert_id() const { return sqlite3_last_insert_rowid(db_); }

void Database::read_blob(const char* table, const char* column, int64_t rowid,
                         const std::function<void(std::string_view)>& sink) {
  sqlite3_blob* blob = nullptr;
  if (sqlite3_blob_open(db_, "main", table, column, rowid, 0, &blob) != SQLITE_OK)
    throw std::runtime_error(path_ + ": cannot open " + table + "." + column + " of row " + std::to_string(rowid) +
                             " for reading: " + sqlite3_errmsg(db_));
  const int size = sqlite3_blob_bytes(blob);
  std::string chunk(1 << 20, '\0');
  for (int done = 0; done < size;) {
    const int n = std::min(static_cast<int>(chunk.size()), size - done);
    if (sqlite3_blob_read(blob, chunk.data(), n, done) != SQLITE_OK) {
      const std::string message = sqlite3_errmsg(db_);
      sqlite3_blob_close(blob);
      throw std::runtime_error(path_ + ": reading " + table + "." + column + ": " + message);
    }
    try {
      sink(std::string_view(chunk.data(), static_cast<size_t>(n)));
    } catch (...) {
      sqlite3_blob_close(blob);
      throw;
    }
    done += n;
  }
  sqlite3_blob_close(blob);
}
int Database::changes() const { return sqlite3_changes(db_); }
int64_t Database::total_changes() const { return sqlite3_total_changes64(db_); }

ReadTransaction::ReadTransaction(Database& db) : db_(db) { db_.exec("BEGIN"); }
ReadTransaction::~ReadTransaction() {
  // Nothing was written: this only ends the snapshot. It must end, or a pooled connection
  // would go on reading an old one.
  try {
    db_.exec("COMMIT");
  } catch (...) {
    try {
      db_.exec("ROLLBACK");
    } catch (...) {
    }
  }
}

Transaction::Transaction(Database& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }
Transaction::~Transaction() {
  if (!done_) {
    try {
      db_.exec("ROLLBACK");
    } catch (...) {
      // The connection is already unusable; the caller sees the original error.
    }
  }
}
void Transaction::commit() {
  db_.exec("COMMIT");
  done_ = true;
}

}  // namespace mapfw::storage
