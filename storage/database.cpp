#include "storage/database.hpp"

#include <sqlite3.h>

namespace pitwall::storage {

Database::Database(const std::string& path, const std::vector<Migration>& migrations)
    : path_(path) {
  open();
  try {
    configure(migrations);
  } catch (...) {
    sqlite3_close_v2(db_);  // the destructor does not run for a throwing constructor
    throw;
  }
}

Database::Database(const std::string& path) : path_(path) {
  open();
}

void Database::open() {
  if (sqlite3_open_v2(path_.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw StorageError("cannot open database " + path_ + ": " + msg);
  }
  // Several processes (shards, a CLI beside the server) may share a file: wait for the lock
  // instead of failing at once.
  sqlite3_busy_timeout(db_, busy_timeout_ms_);
}

void Database::configure(const std::vector<Migration>& migrations) {
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=FULL");
  exec("PRAGMA foreign_keys=ON");
  // Migrate under the write lock, reading the version again once it is held: two processes
  // opening a new file at the same moment (a build and its resume, two shards) must not both
  // create the schema.
  const int latest = migrations.empty() ? 0 : migrations.back().version;
  Transaction tx(*this);
  const int current = schema_version();
  if (current > latest) {
    throw StorageError(path_ + " has schema version " + std::to_string(current) +
                       ", newer than this Pitwall knows (" + std::to_string(latest) +
                       "): upgrade Pitwall to open it");
  }
  for (const auto& m : migrations) {
    if (m.version <= current) continue;
    exec(m.sql);
    exec("PRAGMA user_version=" + std::to_string(m.version));
  }
  tx.commit();
}

Database::~Database() {
  sqlite3_close_v2(db_);
}

void Database::fail(const std::string& what) {
  throw StorageError(path_ + ": " + what + ": " + sqlite3_errmsg(db_));
}

void Database::exec(std::string_view sql) {
  const std::string text(sql);
  char* err = nullptr;
  if (sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw StorageError(path_ + ": " + msg + " in: " + text.substr(0, 120));
  }
}

Statement Database::prepare(std::string_view sql) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt, nullptr) !=
      SQLITE_OK) {
    fail("cannot prepare '" + std::string(sql.substr(0, 120)) + "'");
  }
  return Statement(*this, stmt);
}

int Database::schema_version() {
  auto s = prepare("PRAGMA user_version");
  s.step();
  return static_cast<int>(s.column_int(0));
}

std::string Database::integrity_check() {
  auto s = prepare("PRAGMA integrity_check");
  std::string out;
  while (s.step()) {
    if (!out.empty()) out += "; ";
    out += s.column_text(0);
  }
  return out;
}

void Database::set_busy_timeout(int ms) {
  busy_timeout_ms_ = ms;
  sqlite3_busy_timeout(db_, ms);
}

bool Database::can_begin_write(int wait_ms) {
  sqlite3_busy_timeout(db_, wait_ms);
  const bool ok = sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr) == SQLITE_OK;
  if (ok) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_busy_timeout(db_, busy_timeout_ms_);
  return ok;
}

Database::Transaction::Transaction(Database& db) : db_(db) {
  db_.exec("BEGIN IMMEDIATE");
}

Database::Transaction::~Transaction() {
  if (done_) return;
  try {
    db_.exec("ROLLBACK");
  } catch (...) {
    // Destructors must not throw; SQLite rolls back an open transaction on close anyway.
  }
}

void Database::Transaction::commit() {
  db_.exec("COMMIT");
  done_ = true;
}

Statement::Statement(Statement&& other) noexcept : db_(other.db_), stmt_(other.stmt_) {
  other.stmt_ = nullptr;
}

Statement::~Statement() {
  sqlite3_finalize(stmt_);
}

Statement& Statement::bind(int index, double value) {
  if (sqlite3_bind_double(stmt_, index, value) != SQLITE_OK) db_->fail("bind");
  return *this;
}
Statement& Statement::bind(int index, std::int64_t value) {
  if (sqlite3_bind_int64(stmt_, index, value) != SQLITE_OK) db_->fail("bind");
  return *this;
}
Statement& Statement::bind(int index, std::string_view value) {
  if (sqlite3_bind_text(stmt_, index, value.data(), static_cast<int>(value.size()),
                        SQLITE_TRANSIENT) != SQLITE_OK) {
    db_->fail("bind");
  }
  return *this;
}
Statement& Statement::bind(int index, std::optional<double> value) {
  return value ? bind(index, *value) : bind_null(index);
}
Statement& Statement::bind_null(int index) {
  if (sqlite3_bind_null(stmt_, index) != SQLITE_OK) db_->fail("bind");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  db_->fail("step '" + std::string(sqlite3_sql(stmt_)).substr(0, 120) + "'");
}

void Statement::run() {
  while (step()) {
  }
  reset();
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool Statement::is_null(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}
double Statement::column_double(int column) const {
  return sqlite3_column_double(stmt_, column);
}
std::int64_t Statement::column_int(int column) const {
  return sqlite3_column_int64(stmt_, column);
}
std::string Statement::column_text(int column) const {
  const auto* p = sqlite3_column_text(stmt_, column);
  return p ? std::string(reinterpret_cast<const char*>(p)) : std::string();
}
std::optional<double> Statement::column_optional_double(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_double(column);
}

}  // namespace pitwall::storage
