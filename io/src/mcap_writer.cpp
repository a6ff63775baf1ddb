#include "ndtloc/io/mcap_writer.hpp"

#include <cerrno>
#include <cstring>

#include "compression.hpp"
#include "mcap_format.hpp"

namespace ndtloc::io {
namespace {

using namespace mcap;

// Little-endian fields appended to a record under construction.
struct Bytes {
  std::vector<std::byte>& out;
  template <class T>
  Bytes& num(T v) {
    const auto* b = reinterpret_cast<const std::byte*>(&v);
    out.insert(out.end(), b, b + sizeof(T));
    return *this;
  }
  Bytes& raw(std::span<const std::byte> b) {
    out.insert(out.end(), b.begin(), b.end());
    return *this;
  }
  Bytes& str(std::string_view s) {
    num(static_cast<std::uint32_t>(s.size()));
    return raw(std::as_bytes(std::span(s.data(), s.size())));
  }
};

// <op><u64 length><content>, appended to `out`.
template <class F>
void record(std::vector<std::byte>& out, Op op, F&& content) {
  out.push_back(static_cast<std::byte>(op));
  const std::size_t at = out.size();
  out.resize(at + 8);
  Bytes b{out};
  content(b);
  const std::uint64_t n = out.size() - at - 8;
  std::memcpy(out.data() + at, &n, 8);
}

}  // namespace

McapWriter::McapWriter(const std::string& path, McapWriterOptions options) : path_(path), options_(std::move(options)) {
  if (options_.compression != "zstd" && options_.compression != "lz4" && !options_.compression.empty())
    throw std::runtime_error(path + ": unknown MCAP compression '" + options_.compression + "'");
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  std::vector<std::byte> head(reinterpret_cast<const std::byte*>(kMagic.data()), reinterpret_cast<const std::byte*>(kMagic.data()) + kMagic.size());
  record(head, kHeader, [&](Bytes& b) { b.str(options_.profile).str(options_.library); });
  put(head);
}

McapWriter::~McapWriter() {
  if (!closed_) {
    try {
      close();
    } catch (...) {
    }
  }
  if (file_) std::fclose(file_);
}

void McapWriter::put(std::span<const std::byte> bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw std::runtime_error(path_ + ": write failed at byte " + std::to_string(offset_) + ": " + std::strerror(errno));
  data_crc_ = crc32(bytes, data_crc_);
  offset_ += bytes.size();
}

std::uint16_t McapWriter::add_channel(const McapChannel& c) {
  if (closed_) throw std::logic_error("McapWriter::add_channel after close");
  std::uint16_t schema_id = 0;
  if (!c.type.empty()) {
    const std::string key = c.type + '\n' + c.schema_encoding + '\n' + c.schema;
    auto it = schema_ids_.find(key);
    if (it == schema_ids_.end()) {
      it = schema_ids_.emplace(key, next_schema_++).first;
      std::vector<std::byte> rec;
      record(rec, kSchema, [&](Bytes& b) {
        b.num(it->second).str(c.type).str(c.schema_encoding).str(c.schema);
      });
      schemas_.insert(schemas_.end(), rec.begin(), rec.end());
      pending_definitions_.insert(pending_definitions_.end(), rec.begin(), rec.end());
    }
    schema_id = it->second;
  }
  const std::uint16_t id = next_channel_++;
  std::vector<std::byte> rec;
  record(rec, kChannel, [&](Bytes& b) {
    b.num(id).num(schema_id).str(c.topic).str(c.message_encoding);
    std::vector<std::byte> meta;
    Bytes m{meta};
    if (!c.offered_qos.empty()) m.str("offered_qos_profiles").str(c.offered_qos);
    b.num(static_cast<std::uint32_t>(meta.size())).raw(meta);
  });
  channels_.insert(channels_.end(), rec.begin(), rec.end());
  pending_definitions_.insert(pending_definitions_.end(), rec.begin(), rec.end());
  counts_[id] = 0;
  return id;
}

void McapWriter::write(std::uint16_t channel, std::int64_t log_time_ns, std::int64_t publish_time_ns,
                       std::span<const std::byte> data) {
  if (closed_) throw std::logic_error("McapWriter::write after close");
  if (channel >= next_channel_) throw std::invalid_argument(path_ + ": write on channel " + std::to_string(channel) + ", never added");
  // Schemas and channels go into the chunk ahead of their first message, so every chunk reads on its own.
  chunk_.insert(chunk_.end(), pending_definitions_.begin(), pending_definitions_.end());
  pending_definitions_.clear();
  const auto log = static_cast<std::uint64_t>(log_time_ns), pub = static_cast<std::uint64_t>(publish_time_ns);
  const bool first_in_chunk = chunk_index_.empty();
  chunk_index_[channel].emplace_back(log, chunk_.size());
  record(chunk_, kMessage, [&](Bytes& b) { b.num(channel).num(sequence_[channel]++).num(log).num(pub).raw(data); });
  chunk_start_ = first_in_chunk ? log : std::min(chunk_start_, log);
  chunk_end_ = std::max(chunk_end_, log);
  first_ = message_count_ == 0 ? log : std::min(first_, log);
  last_ = std::max(last_, log);
  ++message_count_;
  ++counts_[channel];
  if (chunk_.size() >= options_.chunk_size) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  const std::uint32_t crc = crc32(chunk_);
  std::span<const std::byte> body = chunk_;
  if (options_.compression == "zstd") {
    compress_zstd(chunk_, options_.zstd_level, compressed_);
    body = compressed_;
  } else if (options_.compression == "lz4") {
    compress_lz4_frame(chunk_, compressed_);
    body = compressed_;
  }
  ChunkIndex ci;
  ci.start = chunk_start_;
  ci.end = chunk_end_;
  ci.offset = offset_;
  ci.compressed = body.size();
  ci.uncompressed = chunk_.size();
  std::vector<std::byte> rec;
  record(rec, kChunk, [&](Bytes& b) {
    b.num(chunk_start_).num(chunk_end_).num(static_cast<std::uint64_t>(chunk_.size())).num(crc).str(options_.compression);
    b.num(static_cast<std::uint64_t>(body.size())).raw(body);
  });
  ci.length = rec.size();
  put(rec);
  const std::uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    // Init-captures: clang 14 cannot capture a structured binding itself.
    ci.index_offsets[channel] = offset_;
    rec.clear();
    record(rec, kMessageIndex, [&, channel = channel, &entries = entries](Bytes& b) {
      b.num(channel).num(static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [t, at] : entries) b.num(t).num(at);
    });
    put(rec);
  }
  ci.index_length = offset_ - index_start;
  chunks_.push_back(std::move(ci));
  chunk_.clear();
  chunk_index_.clear();
  chunk_start_ = chunk_end_ = 0;
}

void McapWriter::close() {
  if (closed_) return;
  closed_ = true;
  flush_chunk();
  if (!pending_definitions_.empty()) put(pending_definitions_);  // channels that never got a message
  std::vector<std::byte> rec;
  record(rec, kDataEnd, [&](Bytes& b) { b.num(data_crc_); });
  put(rec);

  // Summary: each group of records, and where it lies (the summary offset section).
  const std::uint64_t summary_start = offset_;
  std::vector<std::byte> summary;
  std::vector<std::tuple<Op, std::uint64_t, std::uint64_t>> groups;
  const auto group = [&](Op op, const std::vector<std::byte>& records) {
    if (records.empty()) return;
    groups.emplace_back(op, summary_start + summary.size(), records.size());
    summary.insert(summary.end(), records.begin(), records.end());
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  rec.clear();
  record(rec, kStatistics, [&](Bytes& b) {
    b.num(message_count_).num(static_cast<std::uint16_t>(schema_ids_.size())).num(static_cast<std::uint32_t>(next_channel_));
    b.num(std::uint32_t{0}).num(std::uint32_t{0}).num(static_cast<std::uint32_t>(chunks_.size()));
    b.num(first_).num(last_);
    b.num(static_cast<std::uint32_t>(counts_.size() * 10));
    for (const auto& [channel, n] : counts_) b.num(channel).num(n);
  });
  group(kStatistics, rec);
  rec.clear();
  for (const ChunkIndex& ci : chunks_)
    record(rec, kChunkIndex, [&](Bytes& b) {
      b.num(ci.start).num(ci.end).num(ci.offset).num(ci.length);
      b.num(static_cast<std::uint32_t>(ci.index_offsets.size() * 10));
      for (const auto& [channel, at] : ci.index_offsets) b.num(channel).num(at);
      b.num(ci.index_length).str(options_.compression).num(ci.compressed).num(ci.uncompressed);
    });
  group(kChunkIndex, rec);
  const std::uint64_t offsets_start = summary_start + summary.size();
  for (const auto& [op, start, length] : groups)
    record(summary, kSummaryOffset,
           [&, op = op, start = start, length = length](Bytes& b) { b.num(static_cast<std::uint8_t>(op)).num(start).num(length); });
  // The footer; its CRC covers the summary up to and including summary_offset_start.
  summary.push_back(static_cast<std::byte>(kFooter));
  Bytes f{summary};
  f.num(static_cast<std::uint64_t>(kFooterContent)).num(summary_start).num(offsets_start);
  f.num(crc32(summary));
  f.raw(std::as_bytes(std::span(kMagic)));
  put(summary);
  if (std::fflush(file_) != 0) throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
}

}  // namespace ndtloc::io
