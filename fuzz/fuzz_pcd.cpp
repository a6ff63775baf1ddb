// PCD: header and data (ascii, binary, binary_compressed) from memory.
#include "fuzz_support.hpp"
#include "ndtloc/io/pcd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ndtloc::fuzz::refuses_or_reads([&] { (void)ndtloc::io::parse_pcd(ndtloc::fuzz::bytes(data, size), "fuzz.pcd"); });
  return 0;
}
