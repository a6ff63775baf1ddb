// What makes a DDS participant a node of a ROS 2 graph, as each ROS 2 distribution lays it out:
// the gids of ros_discovery_info (rmw_dds_common/msg/ParticipantEntitiesInfo, which `ros2 node
// list` and the graph cache read) and the type hash in each endpoint's USER_DATA.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ndtloc::transport {

// An endpoint's RTPS GUID: the participant's 12-byte prefix and the 4-byte entity id.
using Guid = std::array<std::uint8_t, 16>;

// The graph layouts ROS 2 has had. Humble (and Foxy, Galactic): 24-byte gids (the GUID, zero
// padded), no type hashes. Jazzy (from Iron on: Jazzy, Kilted, Rolling): 16-byte gids and
// "typehash=RIHS01_<sha256>;" in every endpoint's USER_DATA. Jazzy, the newest LTS, by default.
enum class RosDistro : std::uint8_t { Humble, Jazzy };

// "humble", "jazzy", "iron", ... (ROS_DISTRO's values) -> the layout. Throws std::invalid_argument
// naming the distributions it knows for another (a ROS 1 one included).
RosDistro ros_distro_from_name(std::string_view name);
std::string_view name_of(RosDistro distro);

// The gid ROS gives the entity of this GUID: 24 bytes for Humble, 16 from Iron on.
std::vector<std::uint8_t> ros_gid(const Guid& guid, RosDistro distro);

// One node of a participant: its name and its endpoints, as ros_discovery_info lists them.
struct NodeEntities {
  std::string node_namespace = "/", node_name;
  std::vector<Guid> readers, writers;
};

// rmw_dds_common/msg/ParticipantEntitiesInfo {Gid gid; NodeEntitiesInfo[] node_entities_info_seq}
// with NodeEntitiesInfo {string<=256 node_namespace; string<=256 node_name; Gid[] reader_gid_seq;
// Gid[] writer_gid_seq}, as CDR (the 4-byte little-endian encapsulation header, then the data)
// with gids of `distro`. Throws std::invalid_argument for a name longer than 256.
std::vector<std::byte> participant_entities_cdr(const Guid& participant, const std::vector<NodeEntities>& nodes,
                                                RosDistro distro);

// An endpoint's USER_DATA: "typehash=RIHS01_...;" for a type with a known hash from Iron on (for a
// service's requests and replies, pkg/srv/Name_Request and _Response, the service type's, as
// rmw_fastrtps announces them); empty for Humble and for a type without one.
std::string endpoint_user_data(std::string_view ros_type, RosDistro distro);
// The RIHS01 hash in a remote endpoint's USER_DATA ("...;typehash=RIHS01_<64 hex>;..."), empty
// when it has none.
std::string type_hash_of_user_data(std::string_view user_data);

}  // namespace ndtloc::transport
