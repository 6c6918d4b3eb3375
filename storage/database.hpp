#pragma once
// SQLite, wrapped once: RAII handles for the connection and statements, transactions, and
// schema migrations. Every SQL statement of Pitwall lives in storage/; nothing else includes
// sqlite3.h. Durability: WAL journal with synchronous=FULL, so an acknowledged write survives
// a SIGKILL or a power cut, and readers never block the writer.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace pitwall::storage {

class StorageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One schema version: the statements that take the database from version - 1 to version.
struct Migration {
  int version;
  std::string_view sql;
};

class Statement;

class Database {
 public:
  // Opens (creating if needed) the file and applies the migrations whose version is above the
  // file's PRAGMA user_version, each in its own transaction. A file written by a newer
  // Pitwall (user_version above the last migration) is refused rather than misread.
  Database(const std::string& path, const std::vector<Migration>& migrations);
  // One more connection to an existing file that another Database migrates (another process's
  // view of it): opened as it is, nothing applied.
  explicit Database(const std::string& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(std::string_view sql);  // statements without results or parameters
  Statement prepare(std::string_view sql);
  int schema_version();
  std::string integrity_check();  // "ok" when the file is sound
  // How long a statement waits for another connection's lock before it fails (10 s unless
  // set): a process sharing the file (a CLI beside the server) holds it for moments only.
  void set_busy_timeout(int ms);
  // Whether a write transaction can begin within `wait_ms` (BEGIN IMMEDIATE, then ROLLBACK):
  // false when the file is read-only or another connection keeps the write lock. Writes
  // nothing, so it does not notice a full disk. Call outside a transaction.
  bool can_begin_write(int wait_ms);
  const std::string& path() const { return path_; }

  // BEGIN IMMEDIATE ... COMMIT; rolled back if destroyed without commit().
  class Transaction {
   public:
    explicit Transaction(Database& db);
    ~Transaction();
    void commit();

   private:
    Database& db_;
    bool done_ = false;
  };

 private:
  friend class Statement;
  void open();                                               // the file, the busy timeout
  void configure(const std::vector<Migration>& migrations);  // pragmas and migrations
  [[noreturn]] void fail(const std::string& what);
  sqlite3* db_ = nullptr;
  std::string path_;
  int busy_timeout_ms_ = 10'000;
};

class Statement {
 public:
  Statement(Statement&& other) noexcept;
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& operator=(Statement&&) = delete;

  // Parameters are 1-based, as in SQL. A std::nullopt binds NULL.
  Statement& bind(int index, double value);
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, const char* value) { return bind(index, std::string_view(value)); }
  Statement& bind(int index, std::optional<double> value);
  Statement& bind_null(int index);

  bool step();  // true while a row is available
  void run();   // step to completion (statements without results)
  void reset();

  bool is_null(int column) const;
  double column_double(int column) const;
  std::int64_t column_int(int column) const;
  std::string column_text(int column) const;
  std::optional<double> column_optional_double(int column) const;

 private:
  friend class Database;
  Statement(Database& db, sqlite3_stmt* stmt) : db_(&db), stmt_(stmt) {}
  Database* db_;
  sqlite3_stmt* stmt_;
};

}  // namespace pitwall::storage
