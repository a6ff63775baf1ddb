// A DDS participant that a ROS 2 graph sees as a node: topics by ROS name, ROS 2 QoS, the enclave
// user data and the ros_discovery_info topic (so `ros2 node list` shows it), optional DDS Security.
// Fast DDS stays behind this header: writers and readers are typed on the generated messages of
// messages.hpp and instantiated in participant.cpp for each of them.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ndtloc/transport/qos.hpp"
#include "ndtloc/transport/ros_graph.hpp"

namespace ndtloc::transport {

enum class TransportMode : std::uint8_t {
  Default,       // shared memory between processes of one host, UDP otherwise (Fast DDS' default)
  Udp,           // UDPv4 only: for containers or users that share no IPC namespace
  SharedMemory,  // shared memory only: this host only
};

struct ParticipantOptions {
  std::string node_name = "ndtloc";
  std::string node_namespace = "/";
  int domain_id = 0;
  bool localhost_only = false;  // discovery and data on 127.0.0.1 only
  TransportMode transport = TransportMode::Default;
  // Large best-effort samples (a LiDAR cloud of 1-3 MB goes as 18-45 fragments of 64 KB): the UDP
  // socket buffers asked for (the kernel caps them at net.core.rmem_max / wmem_max; 0: its
  // default, ~208 KB, which a burst of fragments overflows) and the shared-memory segment each
  // participant writes its samples in (0: Fast DDS' 512 KB, which holds fewer fragments than one
  // cloud; the segment is a sparse file: pages are taken as samples use them).
  // NDTLOC_DDS_SOCKET_BUFFER and NDTLOC_DDS_SHM_SEGMENT (bytes) set them from the environment.
  std::uint32_t socket_buffer_bytes = 4u << 20;
  std::uint32_t shm_segment_bytes = 16u << 20;
  std::string profiles_file;    // a Fast DDS XML profiles file, loaded before the participant is made
  std::string profile;          // participant profile name in it ("" = the file's default profile)
  // DDS Security: an sros2 enclave directory (identity_ca.cert.pem, cert.pem, key.pem,
  // permissions_ca.cert.pem, governance.p7s, permissions.p7s). Empty: security off.
  std::string security_enclave;
  // The graph layout of the ROS 2 it talks to (ros_graph.hpp): ROS_DISTRO sets it; without it the
  // newest LTS's (16-byte gids and type hashes, from Iron on).
  RosDistro ros_distro = RosDistro::Jazzy;
  // ROS remapping (`-r /imu:=/imu/data`): a reader or writer asked for `from` uses `to`.
  std::vector<std::pair<std::string, std::string>> remaps;

  // Defaults with ROS_DOMAIN_ID, ROS_LOCALHOST_ONLY=1 and ROS_DISTRO honoured, as a ROS 2 node
  // would. Throws std::invalid_argument for a ROS_DOMAIN_ID that is not an integer in 0..232 or a
  // ROS_DISTRO that is not a ROS 2 distribution.
  static ParticipantOptions from_environment(std::string node_name);
};

// The kernel caps a socket's buffers at net.core.rmem_max / wmem_max without a word: what to say
// (and to set) when that is less than `options` ask for; empty when it is not. The daemon and the
// nodes say it when they start.
std::string socket_buffer_warning(const ParticipantOptions& options);

struct TopicInfo {
  std::string topic;  // DDS name (rt/x for ROS topics)
  std::string type;   // DDS type name
  std::size_t writers = 0, readers = 0;
  std::string type_hash;  // RIHS01 from an endpoint's USER_DATA (ROS 2 from Iron on); empty if none said
  friend bool operator==(const TopicInfo&, const TopicInfo&) = default;
};

// A sample as RTPS names it: the GUID of the writer that wrote it and the sequence number it gave it.
// ROS 2 services on Fast DDS are built of these (rmw_fastrtps): a reply carries the identity of the
// request it answers, and a request names the client's reply reader in the writer_guid it relates to.
struct SampleId {
  Guid writer_guid{};
  std::int64_t sequence = 0;
  bool known() const { return writer_guid != Guid{}; }
  friend bool operator==(const SampleId&, const SampleId&) = default;
};

struct ReceiveInfo {
  std::int64_t source_timestamp_ns = 0;
  std::int64_t reception_timestamp_ns = 0;
  SampleId sample;   // this sample's identity
  SampleId related;  // the related sample identity it was written with (unknown when none)
};

class Participant;
namespace detail {
struct Domain;
struct Endpoint;
}

template <class Message>
class Writer {
 public:
  Writer() = default;
  // False when the message could not be sent (not when no one listens).
  bool write(const Message& message);
  // Written with `related` as its related sample identity (a service's request or reply); the
  // written sample's own identity, or nullopt when it could not be sent.
  std::optional<SampleId> write(const Message& message, const SampleId& related);
  Guid guid() const;
  std::size_t matched() const;  // readers matched now
  // Waits until the reader with this GUID is matched; false on timeout.
  bool wait_for_reader(const Guid& reader, std::chrono::milliseconds timeout) const;
  // Waits until at least `count` readers matched; false on timeout.
  bool wait_for_readers(std::size_t count, std::chrono::milliseconds timeout) const;
  // Waits until every reliable reader acknowledged what was written (best-effort readers do not
  // acknowledge); false on timeout.
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) const;
  explicit operator bool() const { return endpoint_ != nullptr; }

 private:
  friend class Participant;
  explicit Writer(std::shared_ptr<detail::Endpoint> e) : endpoint_(std::move(e)) {}
  std::shared_ptr<detail::Endpoint> endpoint_;
};

template <class Message>
class Reader {
 public:
  // Called on the middleware's thread for each valid sample, in order; must not block for long.
  using Callback = std::function<void(const Message&, const ReceiveInfo&)>;
  Reader() = default;
  Guid guid() const;
  std::size_t matched() const;  // writers matched now
  bool wait_for_writers(std::size_t count, std::chrono::milliseconds timeout) const;
  explicit operator bool() const { return endpoint_ != nullptr; }

 private:
  friend class Participant;
  explicit Reader(std::shared_ptr<detail::Endpoint> e) : endpoint_(std::move(e)) {}
  std::shared_ptr<detail::Endpoint> endpoint_;
};

class Participant {
 public:
  // Throws std::runtime_error naming what failed (profiles file, security files, the participant).
  explicit Participant(ParticipantOptions options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const ParticipantOptions& options() const;
  // A ROS name (a topic's or a service's) as this participant uses it: absolute, remaps applied.
  std::string resolve(std::string_view ros_name) const;

  // `topic` is a ROS name (/x -> rt/x), or a raw DDS name when it starts with "dds:".
  // Writers and readers unregister when the last copy of their handle is gone.
  template <class Message>
  Writer<Message> writer(std::string_view topic, const Qos& qos);
  template <class Message>
  Reader<Message> reader(std::string_view topic, const Qos& qos, typename Reader<Message>::Callback on_message);

  // Topics seen on the domain (ours included), by discovery so far.
  std::vector<TopicInfo> topics() const;
  // This participant's ROS 2 gid as its ros_distro lays it out (ros_gid): 16 or 24 bytes.
  std::vector<std::uint8_t> gid() const;

 private:
  std::shared_ptr<detail::Domain> domain_;  // shared with the endpoints, which may outlive this
};

// Bytes of the message's CDR encoding (what a topic's bandwidth counts).
template <class Message>
std::size_t serialized_size(const Message& message);

// The message as CDR with its encapsulation header, as it goes on the wire and as rosbag2 and MCAP
// record it; and back (false for bytes that do not hold a whole message of the type).
template <class Message>
void to_cdr(const Message& message, std::vector<std::byte>& out);
template <class Message>
bool from_cdr(std::span<const std::byte> bytes, Message& out);

}  // namespace ndtloc::transport
