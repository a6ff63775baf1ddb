// rosbag2's sqlite3 storage: tables `topics` (with or without offered_qos_profiles and
// type_description_hash), `messages`, and, in newer files, `schema`, `metadata` and
// `message_definitions`. Split bags are read file after file.
#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <sqlite3.h>

#include "bag_readers.hpp"

namespace ndtloc::io {
namespace {

class Database {
 public:
  explicit Database(const std::string& path) : path_(path) {
    // immutable: no locks, journals or -shm files beside a recording we only read. The path goes
    // into a URI: '%', '?' and '#' in it are escaped.
    std::string uri = "file:";
    for (const char c : path) {
      if (c == '%') uri += "%25";
      else if (c == '?') uri += "%3f";
      else if (c == '#') uri += "%23";
      else uri += c;
    }
    uri += "?immutable=1";
    if (sqlite3_open_v2(uri.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw BagError(path + ": cannot open as sqlite3: " + why);
    }
  }
  ~Database() {
    sqlite3_finalize(messages_);
    sqlite3_close(db_);
  }
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  [[noreturn]] void fail(const std::string& what) const {
    throw BagError(path_ + ": sqlite3: " + what + ": " + sqlite3_errmsg(db_));
  }
  sqlite3_stmt* prepare(const std::string& sql) const {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) fail(sql);
    return s;
  }
  // Rows of a query, each handed to `row`.
  template <class F>
  void each(const std::string& sql, F&& row) const {
    // Finalized however the rows end, a row's refusal included (it leaked the statement).
    const std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> s(prepare(sql), sqlite3_finalize);
    int rc;
    while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) row(s.get());
    if (rc != SQLITE_DONE) fail(sql);
  }
  std::set<std::string> columns(const std::string& table) const {
    std::set<std::string> out;
    each("PRAGMA table_info(" + table + ")", [&](sqlite3_stmt* s) { out.insert(text(s, 1)); });
    return out;
  }
  bool has_table(const std::string& table) const {
    bool found = false;
    each("SELECT name FROM sqlite_master WHERE type='table' AND name='" + table + "'", [&](sqlite3_stmt*) { found = true; });
    return found;
  }
  static std::string text(sqlite3_stmt* s, int col) {
    const auto* p = sqlite3_column_text(s, col);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(s, col))) : "";
  }

  const std::string& path() const { return path_; }
  sqlite3_stmt* messages_ = nullptr;  // the running read, in time order

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

class SqliteBagReader final : public BagReader {
 public:
  explicit SqliteBagReader(const std::vector<std::string>& files) {
    summary_.storage = "sqlite3";
    summary_.files = files;
    bool first = true;
    for (const std::string& f : files) {
      auto db = std::make_unique<Database>(f);
      if (!db->has_table("topics") || !db->has_table("messages"))
        throw BagError(f + ": a sqlite3 file without rosbag2's 'topics' and 'messages' tables");
      std::map<std::string, std::pair<std::string, std::string>> definitions;  // type -> (encoding, text)
      if (db->has_table("message_definitions"))
        db->each("SELECT topic_type, encoding, encoded_message_definition FROM message_definitions", [&](sqlite3_stmt* s) {
          definitions[Database::text(s, 0)] = {Database::text(s, 1), Database::text(s, 2)};
        });
      const auto cols = db->columns("topics");
      const std::string qos = cols.count("offered_qos_profiles") ? "offered_qos_profiles" : "''";
      std::map<std::int64_t, std::uint32_t>& ids = topic_ids_.emplace_back();
      db->each("SELECT id, name, type, serialization_format, " + qos + " FROM topics ORDER BY id", [&](sqlite3_stmt* s) {
        const std::string name = Database::text(s, 1), type = Database::text(s, 2);
        const int existing = summary_.topic_index(name);
        if (existing >= 0) {
          ids[sqlite3_column_int64(s, 0)] = static_cast<std::uint32_t>(existing);
          return;
        }
        BagTopic t;
        t.name = name;
        t.type = type;
        t.encoding_name = Database::text(s, 3);
        t.encoding = t.encoding_name == "cdr" ? MessageEncoding::Cdr : MessageEncoding::Other;
        t.offered_qos = Database::text(s, 4);
        if (const auto d = definitions.find(type); d != definitions.end()) {
          t.definition_encoding = d->second.first;
          t.definition = d->second.second;
        }
        ids[sqlite3_column_int64(s, 0)] = static_cast<std::uint32_t>(summary_.topics.size());
        summary_.topics.push_back(std::move(t));
      });
      db->each("SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id", [&](sqlite3_stmt* s) {
        const auto it = ids.find(sqlite3_column_int64(s, 0));
        if (it == ids.end()) throw BagError(f + ": messages on topic id " + std::to_string(sqlite3_column_int64(s, 0)) + " that the topics table does not define");
        const auto n = static_cast<std::uint64_t>(sqlite3_column_int64(s, 1));
        const std::int64_t t0 = sqlite3_column_int64(s, 2), t1 = sqlite3_column_int64(s, 3);
        summary_.topics[it->second].count += n;
        summary_.messages += n;
        summary_.start_ns = first ? t0 : std::min(summary_.start_ns, t0);
        summary_.end_ns = first ? t1 : std::max(summary_.end_ns, t1);
        first = false;
      });
      std::error_code ec;
      const auto size = std::filesystem::file_size(f, ec);
      if (!ec) summary_.bytes += size;
      dbs_.push_back(std::move(db));
    }
    wanted_.assign(summary_.topics.size(), true);
  }

  const BagSummary& summary() const override { return summary_; }
  void set_topic_filter(const std::vector<std::string>& topics) override {
    wanted_ = wanted_topics(summary_, topics);
  }

  bool next(BagMessage& out) override {
    while (current_ < dbs_.size()) {
      Database& db = *dbs_[current_];
      if (!db.messages_) db.messages_ = db.prepare("SELECT timestamp, topic_id, data FROM messages ORDER BY timestamp, id");
      const int rc = sqlite3_step(db.messages_);
      if (rc == SQLITE_ROW) {
        const auto it = topic_ids_[current_].find(sqlite3_column_int64(db.messages_, 1));
        if (it == topic_ids_[current_].end() || !wanted_[it->second]) continue;
        out.log_time_ns = out.publish_time_ns = sqlite3_column_int64(db.messages_, 0);
        out.topic = it->second;
        const void* blob = sqlite3_column_blob(db.messages_, 2);
        out.data = {static_cast<const std::byte*>(blob), static_cast<std::size_t>(sqlite3_column_bytes(db.messages_, 2))};
        return true;
      }
      if (rc != SQLITE_DONE) db.fail("reading messages");
      sqlite3_finalize(db.messages_);
      db.messages_ = nullptr;
      ++current_;
    }
    return false;
  }

 private:
  BagSummary summary_;
  std::vector<std::unique_ptr<Database>> dbs_;
  std::vector<std::map<std::int64_t, std::uint32_t>> topic_ids_;  // per file: topic id -> topic
  std::vector<bool> wanted_;
  std::size_t current_ = 0;
};

}  // namespace

std::unique_ptr<BagReader> open_sqlite_bag(const std::vector<std::string>& files) {
  return std::make_unique<SqliteBagReader>(files);
}

}  // namespace ndtloc::io
