// What one viewer client has yet to be sent. A message of a droppable channel (clouds, the map)
// replaces the one of its subscription not yet sent, so a slow client gets fewer clouds and never
// an older one; all other messages (poses, TF, status, the protocol's own) wait in order and go
// first, up to `max_ordered` of them: past that the client is not reading and the caller closes it.
// Payloads are shared between clients: a message is encoded once, however many are sent it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <vector>

namespace ndtloc::viewer {

struct Outgoing {
  enum class Kind : std::uint8_t { Text, Data, Time };
  Kind kind = Kind::Data;
  std::uint32_t subscription = 0;  // Data: the client's subscription id
  std::uint64_t stamp_ns = 0;      // Data: receive time; Time: the clock
  std::shared_ptr<const std::vector<std::byte>> payload;  // Text: the JSON; Data: the message (CDR)
};

class SendQueue {
 public:
  explicit SendQueue(std::size_t max_ordered = 1000) : max_ordered_(max_ordered) {}

  // False when the ordered messages are at their limit (the message is not queued).
  bool push(Outgoing message, bool droppable);
  // The next to send: the oldest ordered one, else the latest of the droppable subscriptions in
  // turn.
  std::optional<Outgoing> pop();
  // An unsubscribed subscription's messages go.
  void forget(std::uint32_t subscription);

  bool empty() const { return ordered_.empty() && latest_.empty(); }
  std::size_t ordered() const { return ordered_.size(); }
  std::uint64_t replaced() const { return replaced_; }  // droppable messages never sent (a newer came)

 private:
  std::size_t max_ordered_;
  std::deque<Outgoing> ordered_;
  std::map<std::uint32_t, Outgoing> latest_;  // by subscription
  std::uint32_t last_latest_ = 0;             // the subscription popped last (round robin)
  std::uint64_t replaced_ = 0;
};

}  // namespace ndtloc::viewer
