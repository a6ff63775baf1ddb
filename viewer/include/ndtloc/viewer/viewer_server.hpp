// The viewer's server: one port for HTTP (the page and everything it loads, built into the binary:
// no CDN, no internet) and WebSocket (foxglove.websocket.v1, which our page, Foxglove and Lichtblick
// speak). It runs on a thread of its own; publishing never waits for a client. Per client, clouds
// are latest-only and everything else is kept in order (SendQueue): a slow client gets fewer
// clouds, never a stalled publisher, and never loses a pose for a cloud. Bad input (malformed or
// oversized frames, unknown ops, a client that does not read) is logged and closed or ignored.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ndtloc::viewer {

struct ViewerOptions {
  std::string listen = "127.0.0.1:8765";  // viewer.listen: loopback unless the user opens it
  std::string name = "ndtloc";            // serverInfo's name
  std::size_t max_ordered = 1000;         // per client: ordered messages waiting before it counts as not reading
  std::size_t max_client_message = 1 << 20;  // bytes: a larger frame from a client closes it
  bool log = true;                        // one line on stderr per refused or closed client
};

struct ViewerStatistics {
  std::size_t clients = 0;                // WebSocket clients now
  std::uint64_t connections = 0;          // WebSocket clients ever
  std::uint64_t http_requests = 0;
  std::uint64_t messages_sent = 0;
  std::uint64_t replaced = 0;             // clouds a slow client was not sent (a newer one came)
  std::uint64_t closed_not_reading = 0;   // clients closed for not reading
  std::uint64_t bad_messages = 0;         // client frames ignored (malformed, unknown op, binary)
};

class ViewerServer {
 public:
  // Listens at once (port 0: any free port, see port()). Throws std::runtime_error naming the
  // address when it cannot.
  explicit ViewerServer(ViewerOptions options = {});
  ~ViewerServer();
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  // A channel: a topic, its ROS 2 type (pkg/msg/Name) and ros2msg definition. `droppable`: a slow
  // client may be sent only the latest (clouds). `latched`: a new subscriber is sent the last
  // message at once (/map). Clients connected now are told. Any thread.
  std::uint32_t advertise(const std::string& topic, const std::string& ros2_type, const std::string& definition,
                          bool droppable, bool latched);
  // A message (CDR with its encapsulation header, as on DDS) to every subscriber of the channel.
  // Any thread; never waits.
  void publish(std::uint32_t channel, std::shared_ptr<const std::vector<std::byte>> cdr, std::uint64_t stamp_ns);
  // The data clock (foxglove's time capability), e.g. a replay's.
  void publish_time(std::uint64_t stamp_ns);

  std::uint16_t port() const;
  ViewerStatistics statistics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ndtloc::viewer
