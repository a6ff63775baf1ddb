#include "compression.hpp"

#include <array>
#include <cstring>
#include <stdexcept>
#include <string>

#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>

namespace ndtloc::io {
namespace {

[[noreturn]] void fail(const char* codec, const std::string& why) {
  throw std::runtime_error(std::string(codec) + ": " + why);
}

void check_size(const char* codec, std::size_t got, std::size_t want) {
  if (got != want)
    fail(codec, "decompressed to " + std::to_string(got) + " bytes, the record says " + std::to_string(want));
}

}  // namespace

void decompress_bz2(std::span<const std::byte> in, std::size_t size, std::vector<std::byte>& out) {
  out.resize(size);
  bz_stream s{};
  if (BZ2_bzDecompressInit(&s, 0, 0) != BZ_OK) fail("bz2", "cannot initialise the decoder");
  s.next_in = const_cast<char*>(reinterpret_cast<const char*>(in.data()));
  s.avail_in = static_cast<unsigned>(in.size());
  s.next_out = reinterpret_cast<char*>(out.data());
  s.avail_out = static_cast<unsigned>(size);
  const int rc = BZ2_bzDecompress(&s);
  const std::size_t got = size - s.avail_out;
  BZ2_bzDecompressEnd(&s);
  if (rc != BZ_STREAM_END && !(rc == BZ_OK && got == size))
    fail("bz2", rc == BZ_OK ? "the compressed data ends early" : "corrupt data (code " + std::to_string(rc) + ")");
  check_size("bz2", got, size);
}

void decompress_lz4_frame(std::span<const std::byte> in, std::size_t size, std::vector<std::byte>& out) {
  out.resize(size);
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) fail("lz4", "cannot initialise the decoder");
  std::size_t in_pos = 0, out_pos = 0, hint = 1;
  while (hint != 0 && in_pos < in.size()) {
    std::size_t in_n = in.size() - in_pos, out_n = size - out_pos;
    hint = LZ4F_decompress(ctx, out.data() + out_pos, &out_n, in.data() + in_pos, &in_n, nullptr);
    if (LZ4F_isError(hint)) {
      const std::string why = LZ4F_getErrorName(hint);
      LZ4F_freeDecompressionContext(ctx);
      fail("lz4", why);
    }
    in_pos += in_n;
    out_pos += out_n;
    if (in_n == 0 && out_n == 0) break;  // output full, more input pending
  }
  LZ4F_freeDecompressionContext(ctx);
  if (hint != 0 && out_pos == size && in_pos == in.size()) hint = 0;  // frames without an end mark
  if (hint != 0) fail("lz4", "the compressed data ends early or holds more than the record says");
  check_size("lz4", out_pos, size);
}

void decompress_zstd(std::span<const std::byte> in, std::size_t size, std::vector<std::byte>& out) {
  out.resize(size);
  const std::size_t got = ZSTD_decompress(out.data(), size, in.data(), in.size());
  if (ZSTD_isError(got)) fail("zstd", ZSTD_getErrorName(got));
  check_size("zstd", got, size);
}

void compress_zstd(std::span<const std::byte> in, int level, std::vector<std::byte>& out) {
  out.resize(ZSTD_compressBound(in.size()));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), level);
  if (ZSTD_isError(n)) fail("zstd", ZSTD_getErrorName(n));
  out.resize(n);
}

void compress_lz4_frame(std::span<const std::byte> in, std::vector<std::byte>& out) {
  out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
  const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
  if (LZ4F_isError(n)) fail("lz4", LZ4F_getErrorName(n));
  out.resize(n);
}

void compress_bz2(std::span<const std::byte> in, std::vector<std::byte>& out) {
  unsigned n = static_cast<unsigned>(in.size() + in.size() / 100 + 601);  // bzip2's documented bound
  out.resize(n);
  const int rc = BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &n,
                                          const_cast<char*>(reinterpret_cast<const char*>(in.data())),
                                          static_cast<unsigned>(in.size()), 9, 0, 0);
  if (rc != BZ_OK) fail("bz2", "compression failed (code " + std::to_string(rc) + ")");
  out.resize(n);
}

std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc) {
  // Slicing by 8 (Intel's "slicing-by-8" CRC, 2005): eight table lookups per 8 bytes, ~8x the
  // byte-at-a-time loop - a chunk's CRC is checked on every read.
  static const auto tables = [] {
    std::array<std::array<std::uint32_t, 256>, 8> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (std::size_t j = 1; j < 8; ++j)
      for (std::uint32_t i = 0; i < 256; ++i) t[j][i] = (t[j - 1][i] >> 8) ^ t[0][t[j - 1][i] & 0xFF];
    return t;
  }();
  crc = ~crc;
  const std::byte* p = bytes.data();
  std::size_t n = bytes.size();
  for (; n >= 8; p += 8, n -= 8) {
    std::uint32_t lo, hi;
    std::memcpy(&lo, p, 4);  // little-endian hosts
    std::memcpy(&hi, p + 4, 4);
    lo ^= crc;
    crc = tables[7][lo & 0xFF] ^ tables[6][(lo >> 8) & 0xFF] ^ tables[5][(lo >> 16) & 0xFF] ^ tables[4][lo >> 24] ^
          tables[3][hi & 0xFF] ^ tables[2][(hi >> 8) & 0xFF] ^ tables[1][(hi >> 16) & 0xFF] ^ tables[0][hi >> 24];
  }
  for (; n > 0; ++p, --n) crc = tables[0][(crc ^ static_cast<std::uint8_t>(*p)) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

}  // namespace ndtloc::io
