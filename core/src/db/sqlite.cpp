#include "db/sqlite.hpp"

#include <advpr/error.hpp>

namespace advpr::db {

Connection::Connection(const std::filesystem::path& file) : file_(file) {
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  if (sqlite3_open_v2(file.string().c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK)
    failed("cannot open it");
  sqlite3_busy_timeout(db_, 30000);  // several `advpr run --db` finishing together take turns
}

Connection::~Connection() { sqlite3_close(db_); }

void Connection::failed(const std::string& what) const {
  const int code = db_ ? sqlite3_errcode(db_) : SQLITE_CANTOPEN;
  std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
  if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT)
    fail("results database '{}': {} ({}): the file is not an SQLite database or is damaged; point --db at another "
         "file, or move this one away and add the runs again",
         file_.string(), what, why);
  fail("results database '{}': {} ({})", file_.string(), what, why);
}

void Connection::exec(const std::string& sql) {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string why = message ? message : "";
    sqlite3_free(message);
    failed(fmt::format("'{}' failed: {}", sql.substr(0, 60), why));
  }
}

Statement Connection::prepare(const std::string& sql) {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) failed("cannot prepare '" + sql.substr(0, 60) + "'");
  return Statement(*this, s);
}

Statement& Statement::bind(int i, const std::string& v) {
  sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  return *this;
}
Statement& Statement::bind(int i, double v) {
  sqlite3_bind_double(s_, i, v);
  return *this;
}
Statement& Statement::bind(int i, std::int64_t v) {
  sqlite3_bind_int64(s_, i, v);
  return *this;
}
Statement& Statement::bindNull(int i) {
  sqlite3_bind_null(s_, i);
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(s_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  c_->failed("a statement failed");
}

void Statement::run() {
  while (step()) {
  }
  sqlite3_reset(s_);
  sqlite3_clear_bindings(s_);
}

std::string Statement::text(int column) const {
  const auto* t = sqlite3_column_text(s_, column);
  return t ? reinterpret_cast<const char*>(t) : "";
}

}  // namespace advpr::db
