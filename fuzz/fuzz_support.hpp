// What every harness shares: the input as a file for the readers that take a path, and the rule
// that a parser refuses bad input with std::runtime_error (the error that names what was wrong);
// any other exception escaping it is a finding, as a crash or a sanitizer report is.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeinfo>

namespace ndtloc::fuzz {

inline std::span<const std::byte> bytes(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const std::byte*>(data), size};
}
inline std::string_view text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

inline void write_file(const std::string& path, std::span<const std::byte> input) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (!input.empty()) std::fwrite(input.data(), 1, input.size(), f);
  std::fclose(f);
}

// The input written to this process's scratch file (in /dev/shm when there is one), e.g. ".pcd".
inline std::string as_file(std::span<const std::byte> input, const char* suffix) {
  static const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string path = dir + "/ndtloc_fuzz_" + std::to_string(getpid()) + suffix;
  write_file(path, input);
  return path;
}

// Runs `parse`; a std::runtime_error is the refusal we want; anything else aborts (a finding).
template <class F>
void refuses_or_reads(F&& parse) {
  try {
    parse();
  } catch (const std::runtime_error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ndtloc fuzz: an exception that is not a refusal: %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
}

}  // namespace ndtloc::fuzz
