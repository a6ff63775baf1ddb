// PCD data sections: binary (point-interleaved), binary_compressed (LZF of field-major blocks) and
// ascii (one point per line, parsed in parallel chunks).
#include <algorithm>
#include <bit>
#include <charconv>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include <lzf.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "ndtloc/core/byte_buffer.hpp"
#include "ndtloc/io/mapped_file.hpp"
#include "ndtloc/io/pcd.hpp"
#include "text_scan.hpp"

namespace ndtloc::io {
namespace {

[[noreturn]] void fail_at_byte(std::string_view name, std::size_t offset, const std::string& what) {
  throw PcdError(std::string(name) + ": byte " + std::to_string(offset) + ": " + what);
}

// A size product that does not fit in size_t means the header lies; say so instead of wrapping around.
std::size_t checked_mul(std::size_t a, std::size_t b, std::string_view name, std::size_t offset) {
  if (a != 0 && b > std::numeric_limits<std::size_t>::max() / a) fail_at_byte(name, offset, "data size overflows");
  return a * b;
}

// ---- binary -------------------------------------------------------------------------------------------

template <std::size_t N>
void copy_strided(std::byte* dst, const std::byte* src, std::size_t stride, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) std::memcpy(dst + i * N, src + i * stride, N);
}

void copy_strided(std::byte* dst, const std::byte* src, std::size_t stride, std::size_t bytes, std::size_t n) {
  switch (bytes) {
    case 1: return copy_strided<1>(dst, src, stride, n);
    case 2: return copy_strided<2>(dst, src, stride, n);
    case 4: return copy_strided<4>(dst, src, stride, n);
    case 8: return copy_strided<8>(dst, src, stride, n);
    case 12: return copy_strided<12>(dst, src, stride, n);
    case 16: return copy_strided<16>(dst, src, stride, n);
    default:
      for (std::size_t i = 0; i < n; ++i) std::memcpy(dst + i * bytes, src + i * stride, bytes);
  }
}

void decode_binary(std::span<const std::byte> bytes, const PcdHeader& h, PointCloud& cloud) {
  const std::size_t step = h.point_step();
  const std::byte* src = bytes.data() + h.data_offset;
  std::vector<std::size_t> offsets;
  std::size_t off = 0;
  for (const Field& f : h.fields) {
    offsets.push_back(off);
    off += f.bytes_per_point();
  }
  // Blocks small enough that the interleaved source stays in cache while each field is pulled out.
  const std::size_t block = std::max<std::size_t>(1024, (256u << 10) / std::max<std::size_t>(step, 1));
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, h.points, block), [&](const auto& r) {
    for (std::size_t f = 0; f < h.fields.size(); ++f) {
      const std::size_t bpp = h.fields[f].bytes_per_point();
      copy_strided(cloud.column_bytes(f).data() + r.begin() * bpp, src + r.begin() * step + offsets[f], step, bpp,
                   r.size());
    }
  });
}

// ---- binary_compressed --------------------------------------------------------------------------------

// LZF never expands a run by more than its 3-byte back reference covering at most 264 bytes.
constexpr std::size_t kMaxLzfRatio = 90;

void decode_compressed(std::span<const std::byte> bytes, const PcdHeader& h, std::string_view name,
                       PointCloud& cloud, std::size_t raw_size) {
  const std::size_t at = h.data_offset;
  std::uint32_t compressed = 0;
  std::memcpy(&compressed, bytes.data() + at, 4);
  if (raw_size == 0) return;
  const std::byte* src = bytes.data() + at + 8;
  auto decompress = [&](std::byte* dst) {
    const unsigned got = lzf_decompress(src, compressed, dst, static_cast<unsigned>(raw_size));
    if (got != raw_size)
      fail_at_byte(name, at + 8,
                   got == 0 ? "LZF data is corrupt or decompresses to more than the " + std::to_string(raw_size) +
                                  " bytes the header announces"
                            : "LZF data decompresses to " + std::to_string(got) + " bytes, the header announces " +
                                  std::to_string(raw_size));
  };
  // The decompressed data is field-major: all points of field 0, then field 1, ... which is our layout.
  if (const auto whole = cloud.field_major_bytes(); whole.size() == raw_size) {
    decompress(whole.data());
    return;
  }
  ByteBuffer buffer(raw_size);  // columns padded for alignment: decompress aside, then copy
  decompress(buffer.data());
  std::vector<std::size_t> offsets;
  std::size_t off = 0;
  for (const Field& f : h.fields) {
    offsets.push_back(off);
    off += f.bytes_per_point() * h.points;
  }
  tbb::parallel_for(std::size_t{0}, h.fields.size(), [&](std::size_t f) {
    auto dst = cloud.column_bytes(f);
    std::memcpy(dst.data(), buffer.data() + offsets[f], dst.size());
  });
}

// ---- ascii --------------------------------------------------------------------------------------------
//
// Two passes over ~1 MiB chunks that start at line starts: the first counts the rows of each chunk (SSE2,
// no per-line calls), the second parses each chunk straight into its rows of the cloud. In the data
// section every byte <= 0x20 other than '\n' separates values, and a line of nothing else is skipped.

struct AsciiChunk {
  const char* begin = nullptr;
  const char* end = nullptr;
  std::size_t rows = 0;        // non-blank lines starting in [begin, end)
  std::size_t lines = 0;       // all lines starting in [begin, end)
  std::size_t first_row = 0;   // index of its first row in the cloud
  std::size_t first_line = 0;  // 1-based file line number of its first line
  std::optional<std::string> error;
};

inline bool separator(char c) { return static_cast<unsigned char>(c) <= 0x20 && c != '\n'; }

// Per 64 bytes: a bit mask of newlines and one of bytes > 0x20 ("ink").
struct Masks {
  std::uint64_t newline = 0, ink = 0;
};

inline Masks masks64(const char* p) {
  Masks m;
#if defined(__SSE2__)
  const __m128i nl = _mm_set1_epi8('\n');
  const __m128i space_biased = _mm_set1_epi8(static_cast<char>(0x20 ^ 0x80));
  const __m128i bias = _mm_set1_epi8(static_cast<char>(0x80));
  for (int k = 0; k < 4; ++k) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * k));
    const auto n = static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, nl)));
    // Unsigned "byte > 0x20" as a signed compare of bytes biased by 0x80.
    const auto i = static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpgt_epi8(_mm_xor_si128(v, bias), space_biased)));
    m.newline |= std::uint64_t{n} << (16 * k);
    m.ink |= std::uint64_t{i} << (16 * k);
  }
#else
  for (int k = 0; k < 64; ++k) {
    m.newline |= std::uint64_t{p[k] == '\n'} << k;
    m.ink |= std::uint64_t{static_cast<unsigned char>(p[k]) > 0x20} << k;
  }
#endif
  return m;
}

void count_rows(AsciiChunk& c) {
  bool ink = false;  // the current line has a non-blank byte so far
  auto count = [&](Masks m) {
    while (m.newline != 0) {
      const int bit = std::countr_zero(m.newline);
      const std::uint64_t before = bit == 0 ? 0 : m.ink & ((std::uint64_t{1} << bit) - 1);
      c.rows += ink || before != 0;
      ++c.lines;
      ink = false;
      m.ink = bit == 63 ? 0 : m.ink & ~((std::uint64_t{2} << bit) - 1);
      m.newline &= m.newline - 1;
    }
    ink = ink || m.ink != 0;
  };
  const char* p = c.begin;
  for (; c.end - p >= 64; p += 64) count(masks64(p));
  if (p < c.end) {
    char tail[64];
    std::memset(tail, ' ', sizeof tail);
    std::memcpy(tail, p, static_cast<std::size_t>(c.end - p));
    count(masks64(tail));
  }
  if (ink) {  // a last line without a line break
    ++c.rows;
    ++c.lines;
  } else if (c.end > c.begin && c.end[-1] != '\n') {
    ++c.lines;
  }
}

template <class T>
const char* parse_value(const char* p, const char* end, std::byte* dst, std::string& err) {
  T v{};
  const auto [q, ec] = std::from_chars(p, end, v);
  if (ec == std::errc::result_out_of_range) {
    err = "value '" + std::string(p, q) + "' out of range for " + std::string(to_string(scalar_type_of<T>()));
    return nullptr;
  }
  if (ec != std::errc{} || (q < end && static_cast<unsigned char>(*q) > 0x20)) {
    const char* t = p;
    while (t < end && static_cast<unsigned char>(*t) > 0x20) ++t;
    err = "'" + std::string(p, t) + "' is not a valid " + std::string(to_string(scalar_type_of<T>()));
    return nullptr;
  }
  std::memcpy(dst, &v, sizeof(T));
  return q;
}

using ValueParser = const char* (*)(const char*, const char*, std::byte*, std::string&);

ValueParser parser_for(ScalarType t) {
  return visit_scalar_type(t, []<class T>(T) -> ValueParser { return parse_value<T>; });
}

struct AsciiColumn {
  ValueParser parse;
  std::byte* base;
  std::size_t size;  // bytes per scalar
  std::uint32_t count;
};

void parse_rows(AsciiChunk& c, const std::vector<AsciiColumn>& cols, std::size_t points) {
  std::size_t row = c.first_row;
  std::size_t line = c.first_line;
  std::string err;
  std::size_t expected = 0;
  for (const auto& col : cols) expected += col.count;
  const char* p = c.begin;
  const char* const end = c.end;
  auto failed = [&](const std::string& what) { c.error = "line " + std::to_string(line) + ": " + what; };
  while (row < points) {
    // Skip blank lines, counting them.
    while (p < end && static_cast<unsigned char>(*p) <= 0x20) line += *p++ == '\n';
    if (p == end) return;
    std::size_t seen = 0;
    for (const auto& col : cols) {
      std::byte* dst = col.base + row * col.size * col.count;
      for (std::uint32_t k = 0; k < col.count; ++k, ++seen, dst += col.size) {
        while (p < end && separator(*p)) ++p;
        if (p == end || *p == '\n')
          return failed("expected " + std::to_string(expected) + " values, found " + std::to_string(seen));
        p = col.parse(p, end, dst, err);
        if (p == nullptr) return failed("value " + std::to_string(seen + 1) + ": " + err);
      }
    }
    while (p < end && separator(*p)) ++p;
    if (p < end && *p != '\n') return failed("more than the " + std::to_string(expected) + " values of a point");
    ++row;
  }
}

void decode_ascii(std::span<const std::byte> bytes, const PcdHeader& h, std::string_view name, PointCloud& cloud) {
  const char* const begin = reinterpret_cast<const char*>(bytes.data()) + h.data_offset;
  const char* const end = reinterpret_cast<const char*>(bytes.data()) + bytes.size();

  // Chunk borders depend on the bytes only, so the parse is the same for any thread count.
  constexpr std::size_t kChunk = 1u << 20;
  std::vector<AsciiChunk> chunks;
  for (const char* p = begin; p < end;) {
    const char* stop = p + std::min<std::size_t>(kChunk, static_cast<std::size_t>(end - p));
    if (stop < end) stop = std::min(end, find_line_end(stop, end) + 1);
    AsciiChunk& c = chunks.emplace_back();
    c.begin = p;
    c.end = stop;
    p = stop;
  }
  tbb::parallel_for(std::size_t{0}, chunks.size(), [&](std::size_t i) { count_rows(chunks[i]); });

  std::size_t rows = 0, lines = h.data_line + 1;
  for (auto& c : chunks) {
    c.first_row = rows;
    c.first_line = lines;
    rows += c.rows;
    lines += c.lines;
  }
  if (rows < h.points)
    throw PcdError(std::string(name) + ": line " + std::to_string(lines) + ": found " + std::to_string(rows) +
                   " rows of data, POINTS says " + std::to_string(h.points) + " (file truncated?)");

  std::vector<AsciiColumn> cols;
  for (std::size_t f = 0; f < h.fields.size(); ++f)
    cols.push_back(AsciiColumn{parser_for(h.fields[f].type), cloud.column_bytes(f).data(),
                               size_of(h.fields[f].type), h.fields[f].count});
  tbb::parallel_for(std::size_t{0}, chunks.size(), [&](std::size_t i) {
    if (chunks[i].first_row < h.points) parse_rows(chunks[i], cols, h.points);
  });
  for (const auto& c : chunks)
    if (c.error) throw PcdError(std::string(name) + ": " + *c.error);
}

// Rejects headers whose data cannot be in the file before anything is allocated for it.
std::size_t check_data_size(std::span<const std::byte> bytes, const PcdHeader& h, std::string_view name) {
  const std::size_t available = bytes.size() - h.data_offset;
  const std::size_t raw = checked_mul(h.points, h.point_step(), name, h.data_offset);
  switch (h.data) {
    case PcdData::Binary:
      if (raw > available)
        fail_at_byte(name, h.data_offset,
                     std::to_string(h.points) + " points of " + std::to_string(h.point_step()) + " bytes need " +
                         std::to_string(raw) + " bytes of binary data, the file has " + std::to_string(available) +
                         " (truncated?)");
      break;
    case PcdData::BinaryCompressed: {
      if (available < 8)
        fail_at_byte(name, h.data_offset, "file ends before the compressed and uncompressed sizes (truncated?)");
      std::uint32_t compressed = 0, uncompressed = 0;
      std::memcpy(&compressed, bytes.data() + h.data_offset, 4);
      std::memcpy(&uncompressed, bytes.data() + h.data_offset + 4, 4);
      if (uncompressed != raw)
        fail_at_byte(name, h.data_offset + 4,
                     "uncompressed size " + std::to_string(uncompressed) + " is not POINTS * point size = " +
                         std::to_string(raw));
      if (compressed > available - 8)
        fail_at_byte(name, h.data_offset,
                     "compressed size " + std::to_string(compressed) + " exceeds the " + std::to_string(available - 8) +
                         " bytes left in the file (truncated?)");
      if (raw != 0 && compressed == 0) fail_at_byte(name, h.data_offset, "compressed size is 0 for non-empty data");
      if (raw / kMaxLzfRatio > compressed)
        fail_at_byte(name, h.data_offset,
                     "compressed size " + std::to_string(compressed) + " cannot hold " + std::to_string(raw) +
                         " bytes of LZF data");
      break;
    }
    case PcdData::Ascii: {
      // Each value takes at least one character and one separator.
      std::size_t values = 0;
      for (const Field& f : h.fields) values += f.count;
      if (checked_mul(h.points, values, name, h.data_offset) / 2 > available)
        throw PcdError(std::string(name) + ": line " + std::to_string(h.data_line + 1) + ": " +
                       std::to_string(available) + " bytes of text cannot hold " + std::to_string(h.points) +
                       " points (truncated?)");
      break;
    }
  }
  return raw;
}

template <class Fn> void in_arena(int threads, Fn&& fn) {
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(fn);
  } else {
    fn();
  }
}

}  // namespace

PointCloud parse_pcd(std::span<const std::byte> bytes, std::string_view name, const PcdReadOptions& options,
                     PcdHeader* header) {
  PcdHeader h = parse_pcd_header(bytes, name);
  const std::size_t raw = check_data_size(bytes, h, name);
  PointCloud cloud(h.fields, h.width, h.height);
  cloud.viewpoint = h.viewpoint;
  in_arena(options.threads, [&] {
    switch (h.data) {
      case PcdData::Binary: decode_binary(bytes, h, cloud); break;
      case PcdData::BinaryCompressed: decode_compressed(bytes, h, name, cloud, raw); break;
      case PcdData::Ascii: decode_ascii(bytes, h, name, cloud); break;
    }
    if (options.non_finite == NonFinite::Drop) cloud = drop_non_finite(cloud);
  });
  if (header != nullptr) *header = std::move(h);
  return cloud;
}

PcdHeader read_pcd_header(const std::string& path) {
  const MappedFile file(path, /*populate=*/false);  // only the first lines are read
  return parse_pcd_header(file.bytes(), path);
}

PointCloud read_pcd(const std::string& path, const PcdReadOptions& options, PcdHeader* header) {
  const MappedFile file(path);
  return parse_pcd(file.bytes(), path, options, header);
}

}  // namespace ndtloc::io
