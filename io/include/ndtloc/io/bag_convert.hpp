// A recording of any container rewritten as MCAP with the ROS 2 profile: CDR messages are copied as
// they are (with the definitions the recording holds, or ndtloc's for the types it knows); ROS 1
// messages of the types ndtloc knows are re-serialized as CDR under their ROS 2 type names. Topics of
// other ROS 1 types are listed as skipped.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/mcap_writer.hpp"

namespace ndtloc::io {

struct ConvertReport {
  std::uint64_t written = 0;
  std::vector<std::string> skipped_topics;  // "name (type): why"
  std::uint64_t skipped_messages = 0;
};

// progress(done, total) is called now and then. Throws BagError / msg::MessageError for bad input.
ConvertReport convert_to_mcap(BagReader& in, McapWriter& out,
                              const std::function<void(std::uint64_t, std::uint64_t)>& progress = {});

}  // namespace ndtloc::io
