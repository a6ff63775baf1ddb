// A read-only memory map of a whole file; the bytes stay valid while the object lives.
#pragma once

#include <cstddef>
#include <span>
#include <string>

namespace ndtloc::io {

class MappedFile {
 public:
  // Throws std::runtime_error naming the file and the system's reason when it cannot be opened.
  // populate: read the whole file in at once (for decoding all of it); false maps it lazily.
  explicit MappedFile(const std::string& path, bool populate = true);
  ~MappedFile();
  MappedFile(MappedFile&& other) noexcept;
  MappedFile& operator=(MappedFile&& other) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::span<const std::byte> bytes() const { return {data_, size_}; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  const std::byte* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace ndtloc::io
