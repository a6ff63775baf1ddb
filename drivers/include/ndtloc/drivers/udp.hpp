// Live UDP: a receiver whose socket thread never waits on the consumer (a full queue drops the newest
// datagram and counts it), and a sender for replaying captures, which sends to loopback only.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace ndtloc::drivers {

struct UdpReceiverOptions {
  std::string address = "0.0.0.0";       // interface to bind; a multicast group is not joined here
  std::uint16_t port = 2368;              // 0: any free port (see UdpReceiver::port)
  int receive_buffer_bytes = 16 << 20;    // SO_RCVBUF asked for (the kernel may cap it)
  std::size_t queue_packets = 8192;       // datagrams held for the consumer
  std::size_t max_datagram = 65536;
};

struct ReceivedDatagram {
  std::vector<std::byte> payload;
  std::int64_t stamp_ns = 0;  // receive time, CLOCK_REALTIME
};

struct UdpReceiverStats {
  std::uint64_t received = 0;
  std::uint64_t dropped = 0;  // queue full
};

class UdpReceiver {
 public:
  // Binds and starts the socket thread; throws std::system_error naming address:port.
  explicit UdpReceiver(UdpReceiverOptions options = {});
  ~UdpReceiver();
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;

  std::uint16_t port() const { return port_; }
  // The oldest datagram; false when none came within the timeout. `out` keeps its capacity.
  bool pop(ReceivedDatagram& out, std::chrono::milliseconds timeout);
  UdpReceiverStats stats() const;

 private:
  void run();
  UdpReceiverOptions options_;
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::vector<ReceivedDatagram> ring_;
  std::size_t head_ = 0, size_ = 0;  // guarded by mutex_
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> received_{0}, dropped_{0};
  std::thread thread_;
};

class UdpSender {
 public:
  // Only loopback destinations (127.0.0.0/8, localhost): replays must never reach a real network.
  // Throws std::invalid_argument for any other address, std::system_error when the socket fails.
  UdpSender(const std::string& address, std::uint16_t port);
  ~UdpSender();
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;
  // false when the kernel refused the datagram (counted by the caller).
  bool send(const void* data, std::size_t size);

 private:
  int fd_ = -1;
  std::uint32_t address_ = 0;  // network byte order
  std::uint16_t port_ = 0;     // network byte order
};

// Paces a replay by the capture's own stamps: wait(t) sleeps until t (capture ns) is due at `speed`
// times real time; speed 0 never waits (as fast as possible).
class ReplayClock {
 public:
  explicit ReplayClock(double speed) : speed_(speed) {}
  void wait(std::int64_t capture_ns);
  // When `capture_ns` is due: the first stamp waited for is due when it was waited for.
  // Meaningful once wait() has been called, and for speed > 0.
  std::chrono::steady_clock::time_point due(std::int64_t capture_ns) const;

 private:
  double speed_;
  bool started_ = false;
  std::int64_t first_capture_ns_ = 0;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace ndtloc::drivers
