// The codecs of recording chunks, on their reference libraries: bz2 (ROS 1 bags), LZ4 frames (ROS 1
// bags' roslz4 and MCAP) and zstd (MCAP). Each decompressor fills `out` with exactly `size` bytes or
// throws std::runtime_error saying why (the caller adds the file and offset).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace ndtloc::io {

// The largest chunk a recording may declare (writers use 768 KiB to a few MiB): a corrupt size field
// is refused before gigabytes are allocated for it.
inline constexpr std::size_t kMaxChunkBytes = std::size_t{1} << 30;

void decompress_bz2(std::span<const std::byte> in, std::size_t size, std::vector<std::byte>& out);
void decompress_lz4_frame(std::span<const std::byte> in, std::size_t size, std::vector<std::byte>& out);
void decompress_zstd(std::span<const std::byte> in, std::size_t size, std::vector<std::byte>& out);

void compress_zstd(std::span<const std::byte> in, int level, std::vector<std::byte>& out);
void compress_lz4_frame(std::span<const std::byte> in, std::vector<std::byte>& out);
void compress_bz2(std::span<const std::byte> in, std::vector<std::byte>& out);

// CRC-32 (IEEE 802.3, reflected, as zlib and MCAP compute it), continued from `crc` (0 to start).
std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc = 0);

}  // namespace ndtloc::io
