// Time-ordered reading across the chunks of a recording (ROS 1 bag chunks, MCAP chunks): chunks open
// in order of their first message's time, only while one could still hold the next message, so at
// most the chunks that overlap in time are held decompressed at once.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <vector>

#include "ndtloc/io/bag.hpp"

namespace ndtloc::io {

struct ChunkMessage {
  std::int64_t log_time = 0, publish_time = 0;
  std::uint32_t topic = 0;
  std::span<const std::byte> data;
};

// A chunk's messages, as its loader filled them; `storage` owns the decompressed bytes when the
// messages do not point into the mapped file itself.
struct OpenChunk {
  std::vector<std::byte> storage;
  std::vector<ChunkMessage> messages;
  std::size_t next = 0;
};

class ChunkMerger {
 public:
  struct Pending {
    std::int64_t start_time;  // earliest message; a chunk of unknown times: max(), opened when all else is read
    std::uint64_t id;         // what the loader is given
  };
  using Loader = std::function<void(std::uint64_t id, OpenChunk& chunk)>;

  ChunkMerger() = default;
  // `chunks` in the order to open them (ascending start_time where it is known).
  ChunkMerger(std::vector<Pending> chunks, Loader load) : pending_(std::move(chunks)), load_(std::move(load)) {}

  bool next(BagMessage& out) {
    // A chunk that gave its last message last time is dropped only now: that message's bytes lived in it.
    std::erase_if(open_, [this](OpenChunk& c) {
      if (c.next < c.messages.size()) return false;
      spare_.push_back(std::move(c));
      return true;
    });
    for (;;) {
      const OpenChunk* head = earliest();
      if (next_pending_ >= pending_.size()) break;
      if (head && pending_[next_pending_].start_time > head->messages[head->next].log_time) break;
      open_one();
    }
    OpenChunk* head = earliest();
    if (!head) return false;
    const ChunkMessage& m = head->messages[head->next++];
    out.log_time_ns = m.log_time;
    out.publish_time_ns = m.publish_time;
    out.topic = m.topic;
    out.data = m.data;
    return true;
  }

 private:
  OpenChunk* earliest() {
    OpenChunk* best = nullptr;  // open_ is in opening order, so ties go to the earlier chunk
    for (OpenChunk& c : open_)
      if (c.next < c.messages.size() && (!best || c.messages[c.next].log_time < best->messages[best->next].log_time))
        best = &c;
    return best;
  }
  void open_one() {
    OpenChunk c;
    if (!spare_.empty()) {
      c = std::move(spare_.back());
      spare_.pop_back();
    }
    c.messages.clear();
    c.next = 0;
    load_(pending_[next_pending_++].id, c);
    std::stable_sort(c.messages.begin(), c.messages.end(),
                     [](const ChunkMessage& a, const ChunkMessage& b) { return a.log_time < b.log_time; });
    if (!c.messages.empty()) open_.push_back(std::move(c));
    else spare_.push_back(std::move(c));
  }

  std::vector<Pending> pending_;
  std::size_t next_pending_ = 0;
  Loader load_;
  std::vector<OpenChunk> open_, spare_;
};

}  // namespace ndtloc::io
