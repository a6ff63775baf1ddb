// An uninitialised, 64-byte aligned block of bytes. Blocks of 32 MiB and more are 2 MiB aligned and asked for
// transparent huge pages: a 10M-point map otherwise spends most of its load time in page faults.
#pragma once

#include <cstddef>
#include <memory>

namespace ndtloc {

namespace detail {
struct AlignedFree {
  std::size_t alignment = 64;
  void operator()(std::byte* p) const;
};
}  // namespace detail

class ByteBuffer {
 public:
  ByteBuffer() = default;
  explicit ByteBuffer(std::size_t size);

  std::byte* data() { return data_.get(); }
  const std::byte* data() const { return data_.get(); }
  std::size_t size() const { return size_; }

 private:
  std::unique_ptr<std::byte[], detail::AlignedFree> data_;
  std::size_t size_ = 0;
};

}  // namespace ndtloc
