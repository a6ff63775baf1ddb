#include "ndtloc/drivers/udp.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

namespace ndtloc::drivers {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::system_error(errno, std::generic_category(), what); }

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return std::int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
}

}  // namespace

UdpReceiver::UdpReceiver(UdpReceiverOptions options) : options_(std::move(options)) {
  const std::string where = options_.address + ":" + std::to_string(options_.port);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(options_.port);
  if (inet_pton(AF_INET, options_.address.c_str(), &addr.sin_addr) != 1)
    throw std::invalid_argument("udp: '" + options_.address + "' is not an IPv4 address");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail("udp " + where + ": socket");
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &options_.receive_buffer_bytes, sizeof options_.receive_buffer_bytes);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(fd_);
    errno = err;
    fail("udp " + where + ": bind");
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  ring_.resize(std::max<std::size_t>(options_.queue_packets, 1));
  for (auto& d : ring_) d.payload.reserve(options_.max_datagram);
  thread_ = std::thread([this] { run(); });
}

UdpReceiver::~UdpReceiver() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (fd_ >= 0) ::close(fd_);
}

void UdpReceiver::run() {
  std::vector<std::byte> buffer(options_.max_datagram);
  pollfd p{fd_, POLLIN, 0};
  while (!stop_) {
    if (::poll(&p, 1, 50) <= 0) continue;  // wake up now and then to see stop_
    const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT);
    if (n < 0) continue;
    const std::int64_t stamp = realtime_ns();
    ++received_;
    std::lock_guard lock(mutex_);
    if (size_ == ring_.size()) {
      ++dropped_;  // the consumer is behind: drop rather than wait
      continue;
    }
    ReceivedDatagram& slot = ring_[(head_ + size_) % ring_.size()];
    slot.payload.assign(buffer.begin(), buffer.begin() + n);
    slot.stamp_ns = stamp;
    ++size_;
    ready_.notify_one();
  }
}

bool UdpReceiver::pop(ReceivedDatagram& out, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  if (!ready_.wait_for(lock, timeout, [this] { return size_ > 0; })) return false;
  ReceivedDatagram& slot = ring_[head_];
  out.payload.swap(slot.payload);  // hand over the buffer; the slot takes the consumer's old one
  out.stamp_ns = slot.stamp_ns;
  head_ = (head_ + 1) % ring_.size();
  --size_;
  return true;
}

UdpReceiverStats UdpReceiver::stats() const { return {received_.load(), dropped_.load()}; }

UdpSender::UdpSender(const std::string& address, std::uint16_t port) {
  in_addr a{};
  const std::string host = address == "localhost" ? "127.0.0.1" : address;
  if (inet_pton(AF_INET, host.c_str(), &a) != 1 || (ntohl(a.s_addr) >> 24) != 127)
    throw std::invalid_argument("udp: replays send to loopback only (127.0.0.0/8), not to '" + address + "'");
  address_ = a.s_addr;
  port_ = htons(port);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail("udp sender: socket");
}

UdpSender::~UdpSender() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpSender::send(const void* data, std::size_t size) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = port_;
  addr.sin_addr.s_addr = address_;
  return ::sendto(fd_, data, size, 0, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == static_cast<ssize_t>(size);
}

void ReplayClock::wait(std::int64_t capture_ns) {
  if (speed_ <= 0) return;
  if (!started_) {
    started_ = true;
    first_capture_ns_ = capture_ns;
    start_ = std::chrono::steady_clock::now();
    return;
  }
  std::this_thread::sleep_until(due(capture_ns));
}

std::chrono::steady_clock::time_point ReplayClock::due(std::int64_t capture_ns) const {
  return start_ + std::chrono::nanoseconds(
                      static_cast<std::int64_t>(static_cast<double>(capture_ns - first_capture_ns_) / speed_));
}

}  // namespace ndtloc::drivers
