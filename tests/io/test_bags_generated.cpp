// ROS 1 bags written by the test in each chunk compression (none, bz2, lz4), with chunks that overlap
// in time, several connections on one topic, no index (a crashed recording), cut and mutated copies.
#include <gtest/gtest.h>

#include <bzlib.h>
#include <lz4frame.h>

#include <cstring>
#include <fstream>
#include <map>
#include <random>

#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using Bytes = std::vector<std::byte>;

template <class T>
void put(Bytes& out, T v) {
  const auto* b = reinterpret_cast<const std::byte*>(&v);
  out.insert(out.end(), b, b + sizeof(T));
}
void put_bytes(Bytes& out, std::span<const std::byte> b) { out.insert(out.end(), b.begin(), b.end()); }

struct Field {
  std::string name;
  Bytes value;
};
template <class T>
Field num(const char* name, T v) {
  Field f{name, {}};
  put(f.value, v);
  return f;
}
Field text(const char* name, const std::string& s) {
  return {name, Bytes(reinterpret_cast<const std::byte*>(s.data()), reinterpret_cast<const std::byte*>(s.data()) + s.size())};
}

Bytes header_bytes(const std::vector<Field>& fields) {
  Bytes h;
  for (const auto& f : fields) {
    put(h, static_cast<std::uint32_t>(f.name.size() + 1 + f.value.size()));
    put_bytes(h, std::as_bytes(std::span(f.name)));
    h.push_back(std::byte{'='});
    put_bytes(h, f.value);
  }
  return h;
}
void record(Bytes& out, const std::vector<Field>& fields, std::span<const std::byte> data) {
  const Bytes h = header_bytes(fields);
  put(out, static_cast<std::uint32_t>(h.size()));
  put_bytes(out, h);
  put(out, static_cast<std::uint32_t>(data.size()));
  put_bytes(out, data);
}
std::uint64_t ros_time(std::int64_t ns) {
  return static_cast<std::uint64_t>(ns / 1000000000) | (static_cast<std::uint64_t>(ns % 1000000000) << 32);
}

struct Message {
  std::uint32_t conn;
  std::int64_t t;
  Bytes data;
};
struct Connection {
  std::string topic, type;
};

// A bag v2.0 of the messages, `per_chunk` to a chunk in the given order, indexed unless told not to.
Bytes make_bag(const std::vector<Connection>& conns, const std::vector<Message>& messages, std::size_t per_chunk,
               const std::string& compression, bool indexed = true) {
  Bytes out;
  const std::string magic = "#ROSBAG V2.0\n";
  put_bytes(out, std::as_bytes(std::span(magic)));
  const std::size_t header_at = out.size();
  const auto bag_header = [&](std::uint64_t index_pos, std::uint32_t nconn, std::uint32_t nchunk) {
    Bytes r;
    const Bytes h = header_bytes({num("op", std::uint8_t{3}), num("index_pos", index_pos), num("conn_count", nconn), num("chunk_count", nchunk)});
    put(r, static_cast<std::uint32_t>(h.size()));
    put_bytes(r, h);
    const std::size_t pad = 4096 - h.size() - 8;
    put(r, static_cast<std::uint32_t>(pad));
    r.resize(r.size() + pad, std::byte{' '});
    return r;
  };
  put_bytes(out, bag_header(0, 0, 0));
  const auto connection = [&](Bytes& o, std::uint32_t id) {
    const Bytes data = header_bytes({text("topic", conns[id].topic), text("type", conns[id].type), text("md5sum", "0123"),
                                     text("message_definition", "# test\n")});
    record(o, {num("op", std::uint8_t{7}), num("conn", id), text("topic", conns[id].topic)}, data);
  };
  struct Info {
    std::uint64_t pos;
    std::int64_t start, end;
    std::map<std::uint32_t, std::uint32_t> counts;
  };
  std::vector<Info> infos;
  std::vector<bool> written(conns.size());
  for (std::size_t i = 0; i < messages.size(); i += per_chunk) {
    Bytes chunk;
    Info info{out.size(), messages[i].t, messages[i].t, {}};
    std::map<std::uint32_t, std::vector<std::pair<std::int64_t, std::uint32_t>>> index;
    for (std::size_t k = i; k < std::min(messages.size(), i + per_chunk); ++k) {
      const Message& m = messages[k];
      if (!written[m.conn]) connection(chunk, m.conn), written[m.conn] = true;
      index[m.conn].emplace_back(m.t, static_cast<std::uint32_t>(chunk.size()));
      record(chunk, {num("op", std::uint8_t{2}), num("conn", m.conn), num("time", ros_time(m.t))}, m.data);
      info.start = std::min(info.start, m.t), info.end = std::max(info.end, m.t);
      ++info.counts[m.conn];
    }
    Bytes packed;
    if (compression == "bz2") {
      unsigned n = static_cast<unsigned>(chunk.size() * 2 + 600);
      packed.resize(n);
      BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(packed.data()), &n, reinterpret_cast<char*>(chunk.data()),
                               static_cast<unsigned>(chunk.size()), 9, 0, 0);
      packed.resize(n);
    } else if (compression == "lz4") {
      packed.resize(LZ4F_compressFrameBound(chunk.size(), nullptr));
      packed.resize(LZ4F_compressFrame(packed.data(), packed.size(), chunk.data(), chunk.size(), nullptr));
    } else {
      packed = chunk;
    }
    record(out, {num("op", std::uint8_t{5}), text("compression", compression), num("size", static_cast<std::uint32_t>(chunk.size()))}, packed);
    for (const auto& [conn, entries] : index) {
      Bytes d;
      for (const auto& [t, off] : entries) put(d, ros_time(t)), put(d, off);
      record(out, {num("op", std::uint8_t{4}), num("ver", std::uint32_t{1}), num("conn", conn), num("count", static_cast<std::uint32_t>(entries.size()))}, d);
    }
    infos.push_back(std::move(info));
  }
  if (!indexed) return out;
  const std::uint64_t index_pos = out.size();
  for (std::uint32_t c = 0; c < conns.size(); ++c) connection(out, c);
  for (const Info& info : infos) {
    Bytes d;
    for (const auto& [conn, n] : info.counts) put(d, conn), put(d, n);
    record(out, {num("op", std::uint8_t{6}), num("ver", std::uint32_t{1}), num("chunk_pos", info.pos), num("start_time", ros_time(info.start)),
                 num("end_time", ros_time(info.end)), num("count", static_cast<std::uint32_t>(info.counts.size()))}, d);
  }
  const Bytes h = bag_header(index_pos, static_cast<std::uint32_t>(conns.size()), static_cast<std::uint32_t>(infos.size()));
  std::copy(h.begin(), h.end(), out.begin() + static_cast<std::ptrdiff_t>(header_at));
  return out;
}

void save(const std::string& path, std::span<const std::byte> b) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Two IMU connections on one topic and a fix topic; times shuffled so chunks overlap.
std::vector<Message> sample_messages(std::size_t n) {
  std::mt19937 rng(3);
  std::vector<Message> out;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t t = 1432235498'000000000 + static_cast<std::int64_t>(i) * 33'000'000 +
                           std::uniform_int_distribution<int>(-60'000'000, 60'000'000)(rng);
    Message m{static_cast<std::uint32_t>(i % 3), t, {}};
    if (m.conn < 2) {
      io::msg::Imu imu;
      imu.header = {t, "imu_link"};
      imu.angular_velocity = {static_cast<double>(i), 0, 0};
      io::msg::encode(imu, io::MessageEncoding::Ros1, m.data);
    } else {
      io::msg::NavSatFix fix;
      fix.header = {t, "gps"};
      fix.latitude = static_cast<double>(i);
      io::msg::encode(fix, io::MessageEncoding::Ros1, m.data);
    }
    out.push_back(std::move(m));
  }
  return out;
}
const std::vector<Connection> kConnections = {{"/imu", "sensor_msgs/Imu"}, {"/imu", "sensor_msgs/Imu"}, {"/fix", "sensor_msgs/NavSatFix"}};

class Ros1Compression : public ::testing::TestWithParam<const char*> {};

TEST_P(Ros1Compression, IndexedAndUnindexedBagsReadInTimeOrder) {
  testing::TempDir dir;
  const auto messages = sample_messages(300);
  auto sorted = messages;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Message& a, const Message& b) { return a.t < b.t; });
  for (bool indexed : {true, false}) {
    SCOPED_TRACE(indexed ? "indexed" : "unindexed");
    save(dir.file("a.bag"), make_bag(kConnections, messages, 40, GetParam(), indexed));
    const auto bag = io::open_bag(dir.file("a.bag"));
    const auto& s = bag->summary();
    EXPECT_EQ(s.storage, "ros1");
    EXPECT_EQ(s.messages, 300u);
    ASSERT_EQ(s.topics.size(), 2u);  // the two /imu connections are one topic
    EXPECT_EQ(s.topics[static_cast<std::size_t>(s.topic_index("/imu"))].count, 200u);
    EXPECT_EQ(s.start_ns, sorted.front().t);
    EXPECT_EQ(s.end_ns, sorted.back().t);
    EXPECT_EQ(s.warnings.empty(), indexed);
    io::BagMessage m;
    std::size_t i = 0;
    while (bag->next(m)) {
      ASSERT_LT(i, sorted.size());
      EXPECT_EQ(m.log_time_ns, sorted[i].t) << i;
      EXPECT_TRUE(std::equal(m.data.begin(), m.data.end(), sorted[i].data.begin(), sorted[i].data.end())) << i;
      ++i;
    }
    EXPECT_EQ(i, 300u);
  }
}

INSTANTIATE_TEST_SUITE_P(Chunks, Ros1Compression, ::testing::Values("none", "bz2", "lz4"));

TEST(Ros1Bag, CutAndMutatedBagsReadOrFailWithTheOffset) {
  testing::TempDir dir;
  for (const char* compression : {"none", "bz2", "lz4"}) {
    SCOPED_TRACE(compression);
    const Bytes bag = make_bag(kConnections, sample_messages(90), 20, compression);
    std::size_t cut_reads = 0;
    for (std::size_t cut = 0; cut < bag.size(); cut += 97) {
      save(dir.file("c.bag"), std::span(bag).first(cut));
      try {
        const auto b = io::open_bag(dir.file("c.bag"));
        io::BagMessage m;
        std::size_t n = 0;
        while (b->next(m)) ++n;
        EXPECT_LE(n, 90u);
        if (cut < bag.size() - 500) { EXPECT_FALSE(b->summary().warnings.empty()) << cut; }
        ++cut_reads;
      } catch (const io::BagError& e) {
        EXPECT_NE(std::string(e.what()).find("byte"), std::string::npos) << e.what();
      }
    }
    EXPECT_GT(cut_reads, 10u);
    std::mt19937 rng(5);
    for (int round = 0; round < 250; ++round) {
      Bytes copy = bag;
      for (int k = 0; k < 3; ++k) copy[rng() % copy.size()] ^= static_cast<std::byte>(1 + rng() % 255);
      save(dir.file("m.bag"), copy);
      try {
        const auto b = io::open_bag(dir.file("m.bag"));
        io::BagMessage m;
        while (b->next(m)) {
          const auto& t = b->summary().topics.at(m.topic);
          try {
            if (io::msg::type_of(t.type) == io::msg::Type::Imu) io::msg::decode_as<io::msg::Imu>(m.data, t.encoding);
          } catch (const io::msg::MessageError&) {
          }
        }
      } catch (const io::BagError& e) {
        EXPECT_NE(std::string(e.what()).find(dir.file("m.bag")), std::string::npos) << e.what();
      }
    }
  }
}

TEST(RosMessages, MalformedMessagesAreRefusedWithTheField) {
  io::msg::Imu imu;
  imu.header.frame_id = "imu_link";
  std::vector<std::byte> cdr;
  io::msg::encode(imu, io::MessageEncoding::Cdr, cdr);
  try {
    io::msg::decode_as<io::msg::Imu>(std::span(cdr).first(cdr.size() - 9), io::MessageEncoding::Cdr);
    ADD_FAILURE() << "a short Imu was accepted";
  } catch (const io::msg::MessageError& e) {
    EXPECT_NE(std::string(e.what()).find("linear_acceleration_covariance"), std::string::npos) << e.what();
  }
  // A sequence longer than the bytes left is refused before it is allocated.
  io::msg::TFMessage tf;
  std::vector<std::byte> bytes;
  io::msg::encode(tf, io::MessageEncoding::Ros1, bytes);
  bytes[3] = std::byte{0x7f};
  EXPECT_THROW(io::msg::decode_as<io::msg::TFMessage>(bytes, io::MessageEncoding::Ros1), io::msg::MessageError);
  // XCDR2 and other encapsulations are named, not misread.
  cdr[1] = std::byte{7};
  EXPECT_THROW(io::msg::decode_as<io::msg::Imu>(cdr, io::MessageEncoding::Cdr), io::msg::MessageError);
  EXPECT_EQ(io::msg::type_of("sensor_msgs/PointCloud2"), io::msg::Type::PointCloud2);
  EXPECT_EQ(io::msg::type_of("sensor_msgs/msg/PointCloud2"), io::msg::Type::PointCloud2);
  EXPECT_EQ(io::msg::type_of("ouster_ros/PacketMsg"), io::msg::Type::OusterPacket);
  EXPECT_EQ(io::msg::type_of("std_msgs/String"), io::msg::Type::Unknown);
}

}  // namespace
}  // namespace ndtloc
