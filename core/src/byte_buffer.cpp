#include "ndtloc/core/byte_buffer.hpp"

#include <algorithm>
#include <new>

#include <sys/mman.h>

namespace ndtloc {

namespace {
constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kHugeThreshold = std::size_t{32} << 20;
}  // namespace

void detail::AlignedFree::operator()(std::byte* p) const { ::operator delete[](p, std::align_val_t{alignment}); }

ByteBuffer::ByteBuffer(std::size_t size) : size_(size) {
  const std::size_t alignment = size >= kHugeThreshold ? kHugePage : 64;
  auto* p = static_cast<std::byte*>(::operator new[](std::max<std::size_t>(size, 1), std::align_val_t{alignment}));
  data_ = std::unique_ptr<std::byte[], detail::AlignedFree>(p, detail::AlignedFree{alignment});
  if (alignment == kHugePage) ::madvise(p, size / kHugePage * kHugePage, MADV_HUGEPAGE);  // a hint; failure is fine
}

}  // namespace ndtloc
