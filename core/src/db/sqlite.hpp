// Internal to libadvpr_core: the few SQLite calls the results database needs,
// with errors that name the database file.
#pragma once
#include <sqlite3.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace advpr::db {

class Statement;

class Connection {
 public:
  explicit Connection(const std::filesystem::path& file);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  void exec(const std::string& sql);
  Statement prepare(const std::string& sql);
  std::int64_t lastInsertId() const { return sqlite3_last_insert_rowid(db_); }
  const std::filesystem::path& file() const { return file_; }
  [[noreturn]] void failed(const std::string& what) const;

 private:
  friend class Statement;
  friend class Transaction;
  sqlite3* db_ = nullptr;
  std::filesystem::path file_;
};

class Statement {
 public:
  Statement(Connection& c, sqlite3_stmt* s) : c_(&c), s_(s) {}
  Statement(Statement&& o) noexcept : c_(o.c_), s_(o.s_) { o.s_ = nullptr; }
  ~Statement() { sqlite3_finalize(s_); }
  Statement& bind(int i, const std::string& v);
  Statement& bind(int i, double v);
  Statement& bind(int i, std::int64_t v);
  Statement& bindNull(int i);
  bool step();  // true: a row is ready
  void run();   // step to the end, then reset for the next bind
  std::string text(int column) const;
  bool isNull(int column) const { return sqlite3_column_type(s_, column) == SQLITE_NULL; }
  int type(int column) const { return sqlite3_column_type(s_, column); }
  double real(int column) const { return sqlite3_column_double(s_, column); }
  std::int64_t integer(int column) const { return sqlite3_column_int64(s_, column); }
  int columns() const { return sqlite3_column_count(s_); }
  std::string columnName(int column) const { return sqlite3_column_name(s_, column); }

 private:
  Connection* c_;
  sqlite3_stmt* s_;
};

// Rolls back unless committed: a run is in the database whole or not at all.
class Transaction {
 public:
  explicit Transaction(Connection& c) : c_(c) { c_.exec("BEGIN IMMEDIATE"); }
  ~Transaction() {
    if (!done_) sqlite3_exec(c_.db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void commit() {
    c_.exec("COMMIT");
    done_ = true;
  }

 private:
  Connection& c_;
  bool done_ = false;
};

}  // namespace advpr::db
