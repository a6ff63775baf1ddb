// Bounds-checked little-endian reads out of a container file's bytes; every failure names the file
// and the byte offset.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

#include "ndtloc/io/bag.hpp"

namespace ndtloc::io {

[[noreturn]] inline void throw_at(const std::string& file, std::uint64_t offset, const std::string& why) {
  throw BagError(file + ": byte " + std::to_string(offset) + ": " + why);
}

class ByteReader {
 public:
  // base: where bytes[0] lies in the file (or in the decompressed chunk, for messages inside one).
  ByteReader(std::span<const std::byte> bytes, const std::string& file, std::uint64_t base = 0)
      : bytes_(bytes), file_(&file), base_(base) {}

  std::size_t remaining() const { return bytes_.size() - pos_; }
  bool empty() const { return pos_ == bytes_.size(); }
  std::size_t position() const { return pos_; }
  std::uint64_t offset() const { return base_ + pos_; }
  const std::string& file() const { return *file_; }

  template <class T>
  T read(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::span<const std::byte> bytes(std::uint64_t n, const char* what) {
    need(n, what);
    const auto s = bytes_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return s;
  }
  std::string_view string(std::uint64_t n, const char* what) {
    const auto s = bytes(n, what);
    return {reinterpret_cast<const char*>(s.data()), s.size()};
  }
  // A uint32 length, then that many bytes.
  std::string_view string32(const char* what) { return string(read<std::uint32_t>(what), what); }
  void skip(std::uint64_t n, const char* what) { bytes(n, what); }

  [[noreturn]] void fail(const std::string& why) const { throw_at(*file_, offset(), why); }

 private:
  void need(std::uint64_t n, const char* what) const {
    if (n > remaining())
      fail(std::string(what) + ": needs " + std::to_string(n) + " bytes, " + std::to_string(remaining()) +
           " left");
  }
  std::span<const std::byte> bytes_;
  const std::string* file_;
  std::uint64_t base_;
  std::size_t pos_ = 0;
};

}  // namespace ndtloc::io
