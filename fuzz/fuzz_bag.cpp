// Recordings as open_bag() meets them: ROS 1 .bag (chunks bz2/lz4, indexed or not), rosbag2 .db3
// (SQLite) and MCAP (chunks zstd/lz4): the file opened and read to the end (at most 10,000 messages).
#include "fuzz_support.hpp"
#include "ndtloc/io/bag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // open_bag tells the formats apart by their magic bytes, not the name.
  const std::string path = ndtloc::fuzz::as_file(ndtloc::fuzz::bytes(data, size), ".recording");
  ndtloc::fuzz::refuses_or_reads([&] {
    auto bag = ndtloc::io::open_bag(path);
    ndtloc::io::BagMessage m;
    for (int i = 0; i < 10000 && bag->next(m); ++i) {
    }
  });
  return 0;
}
