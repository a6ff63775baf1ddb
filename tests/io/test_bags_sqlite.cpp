// rosbag2 sqlite3 files of each schema generation, written by the test: without offered_qos_profiles
// (Dashing), with it (Foxy..Humble), with schema, metadata, message_definitions and
// type_description_hash (Iron and later); split bags with and without metadata.yaml.
#include <gtest/gtest.h>

#include <sqlite3.h>

#include <filesystem>
#include <fstream>

#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

enum class Schema { Dashing, Humble, Jazzy };

void exec(sqlite3* db, const std::string& sql) {
  char* error = nullptr;
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK) << sql << ": " << (error ? error : "");
}

// A .db3 with /imu (Imu) and /fix (NavSatFix) messages at 10 ms steps from t0, in shuffled row order.
void make_db3(const std::string& path, Schema schema, std::int64_t t0, int n) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  const bool qos = schema != Schema::Dashing, jazzy = schema == Schema::Jazzy;
  exec(db, std::string("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
                       "serialization_format TEXT NOT NULL") + (qos ? ", offered_qos_profiles TEXT NOT NULL" : "") +
               (jazzy ? ", type_description_hash TEXT NOT NULL" : "") + ")");
  exec(db, "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, data BLOB NOT NULL)");
  if (jazzy) {
    exec(db, "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL)");
    exec(db, "INSERT INTO schema VALUES (4, 'jazzy')");
    exec(db, "CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL)");
    exec(db, "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL, encoding TEXT NOT NULL, "
             "encoded_message_definition TEXT NOT NULL, type_description_hash TEXT NOT NULL)");
    exec(db, "INSERT INTO message_definitions VALUES (1, 'sensor_msgs/msg/Imu', 'ros2msg', 'the Imu definition', 'RIHS01_1')");
  }
  const std::string extra = std::string(qos ? ", '- history: 1\n  depth: 10\n'" : "") + (jazzy ? ", 'RIHS01_1'" : "");
  exec(db, "INSERT INTO topics VALUES (1, '/imu', 'sensor_msgs/msg/Imu', 'cdr'" + extra + ")");
  exec(db, "INSERT INTO topics VALUES (2, '/fix', 'sensor_msgs/msg/NavSatFix', 'cdr'" + extra + ")");
  sqlite3_stmt* insert = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)", -1, &insert, nullptr);
  std::vector<std::byte> bytes;
  for (int k = 0; k < n; ++k) {
    const int i = (k * 7) % n;  // rows out of time order
    const std::int64_t t = t0 + i * 10'000'000;
    if (i % 5 == 0) {
      io::msg::NavSatFix fix;
      fix.header.stamp_ns = t;
      fix.latitude = i;
      io::msg::encode(fix, io::MessageEncoding::Cdr, bytes);
      sqlite3_bind_int(insert, 1, 2);
    } else {
      io::msg::Imu imu;
      imu.header.stamp_ns = t;
      imu.angular_velocity.x() = i;
      io::msg::encode(imu, io::MessageEncoding::Cdr, bytes);
      sqlite3_bind_int(insert, 1, 1);
    }
    sqlite3_bind_int64(insert, 2, t);
    sqlite3_bind_blob(insert, 3, bytes.data(), static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(insert), SQLITE_DONE);
    sqlite3_reset(insert);
  }
  sqlite3_finalize(insert);
  sqlite3_close(db);
}

// Times strictly in order, each message holding its index (its time's step from t0).
void expect_in_order(io::BagReader& bag, std::int64_t t0, int n) {
  io::BagMessage m;
  int count = 0;
  std::int64_t last = -1;
  while (bag.next(m)) {
    EXPECT_GT(m.log_time_ns, last);
    last = m.log_time_ns;
    const auto& t = bag.summary().topics[m.topic];
    const double index = static_cast<double>((m.log_time_ns - t0) / 10'000'000);
    if (t.name == "/fix") EXPECT_EQ(io::msg::decode_as<io::msg::NavSatFix>(m.data, t.encoding).latitude, index);
    else EXPECT_EQ(io::msg::decode_as<io::msg::Imu>(m.data, t.encoding).angular_velocity.x(), index);
    ++count;
  }
  EXPECT_EQ(count, n);
}

TEST(BagSqlite, EverySchemaGenerationReads) {
  testing::TempDir dir;
  for (const Schema schema : {Schema::Dashing, Schema::Humble, Schema::Jazzy}) {
    // A name a URI would misread unescaped.
    const std::string path = dir.file("b#" + std::to_string(static_cast<int>(schema)) + "?%20.db3");
    make_db3(path, schema, 1'000'000'000, 100);
    const auto bag = io::open_bag(path);
    const auto& s = bag->summary();
    EXPECT_EQ(s.storage, "sqlite3");
    EXPECT_EQ(s.messages, 100u);
    ASSERT_EQ(s.topics.size(), 2u);
    EXPECT_EQ(s.topics[0].count, 80u);
    EXPECT_EQ(s.topics[1].count, 20u);
    EXPECT_EQ(s.start_ns, 1'000'000'000);
    EXPECT_EQ(s.end_ns, 1'000'000'000 + 99 * 10'000'000);
    EXPECT_EQ(s.topics[0].offered_qos.empty(), schema == Schema::Dashing);
    EXPECT_EQ(s.topics[0].definition, schema == Schema::Jazzy ? "the Imu definition" : "");
    expect_in_order(*bag, 1'000'000'000, 100);
  }
}

// Found by fuzz_bag (LeakSanitizer): a message on a topic the topics table does not define is
// refused, and the statement that was reading the rows is finalized (it leaked).
TEST(BagSqlite, AMessageOnAnUndefinedTopicIsRefusedWithoutALeak) {
  testing::TempDir dir;
  const std::string path = dir.file("bad.db3");
  make_db3(path, Schema::Humble, 1'000'000'000, 10);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  exec(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES (7, 5, x'00')");
  sqlite3_close(db);
  try {
    io::open_bag(path);
    ADD_FAILURE() << "a message on topic id 7 was accepted";
  } catch (const io::BagError& e) {
    EXPECT_NE(std::string(e.what()).find("topic id 7 that the topics table does not define"), std::string::npos) << e.what();
  }
}

TEST(BagSqlite, SplitBagsReadAsOneRecording) {
  testing::TempDir dir;
  const auto split = dir.path() / "split";
  std::filesystem::create_directories(split);
  make_db3((split / "split_0.db3").string(), Schema::Humble, 1'000'000'000, 50);
  make_db3((split / "split_1.db3").string(), Schema::Humble, 1'500'000'000, 50);
  for (bool with_metadata : {false, true}) {
    SCOPED_TRACE(with_metadata ? "metadata.yaml" : "no metadata.yaml");
    if (with_metadata)
      std::ofstream(split / "metadata.yaml") << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
                                                "  relative_file_paths:\n    - split_0.db3\n    - split_1.db3\n";
    const auto bag = io::open_bag(split.string());
    EXPECT_EQ(bag->summary().files.size(), 2u);
    EXPECT_EQ(bag->summary().messages, 100u);
    EXPECT_EQ(bag->summary().topics.size(), 2u);  // the same topics in both files
    EXPECT_EQ(bag->summary().topics[0].count, 80u);
    io::BagMessage m;
    std::size_t n = 0;
    std::int64_t last = -1;
    while (bag->next(m)) {
      EXPECT_GT(m.log_time_ns, last);
      last = m.log_time_ns;
      ++n;
    }
    EXPECT_EQ(n, 100u);
  }
  std::ofstream(split / "metadata.yaml") << "rosbag2_bagfile_information:\n  relative_file_paths:\n    - missing_0.db3\n";
  try {
    io::open_bag(split.string());
    ADD_FAILURE() << "a metadata.yaml naming a missing file was accepted";
  } catch (const io::BagError& e) {
    EXPECT_NE(std::string(e.what()).find("missing_0.db3, which is not there"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ndtloc
