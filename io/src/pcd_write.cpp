// PCD writer for the three encodings, header as PCL 1.x writes it (VERSION 0.7).
#include <charconv>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>

#include <lzf.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "ndtloc/io/pcd.hpp"

namespace ndtloc::io {
namespace {

template <class T> void append_number(std::string& out, T v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, end);
}

std::string make_header(const PointCloud& cloud, PcdData data) {
  std::string h = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const Field& f : cloud.fields()) {
    if (f.name.empty() || f.name.find_first_of(" \t\r\n") != std::string::npos)
      throw PcdError("cannot write field '" + f.name + "': PCD field names must be non-empty words");
    h += ' ' + f.name;
  }
  h += "\nSIZE";
  for (const Field& f : cloud.fields()) h += ' ' + std::to_string(size_of(f.type));
  h += "\nTYPE";
  for (const Field& f : cloud.fields()) (h += ' ') += pcd_type_letter(f.type);
  h += "\nCOUNT";
  for (const Field& f : cloud.fields()) h += ' ' + std::to_string(f.count);
  h += "\nWIDTH " + std::to_string(cloud.width()) + "\nHEIGHT " + std::to_string(cloud.height()) + "\nVIEWPOINT";
  for (double v : cloud.viewpoint.origin) append_number(h += ' ', v);
  for (double v : cloud.viewpoint.orientation) append_number(h += ' ', v);
  h += "\nPOINTS " + std::to_string(cloud.size()) + "\nDATA " + std::string(to_string(data)) + '\n';
  return h;
}

void append_binary(std::string& out, const PointCloud& cloud) {
  std::size_t step = 0;
  for (const Field& f : cloud.fields()) step += f.bytes_per_point();
  const std::size_t start = out.size();
  out.resize(start + cloud.size() * step);
  std::byte* dst = reinterpret_cast<std::byte*>(out.data() + start);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), 1 << 14), [&](const auto& r) {
    std::size_t off = 0;
    for (std::size_t f = 0; f < cloud.fields().size(); ++f) {
      const std::size_t bpp = cloud.fields()[f].bytes_per_point();
      const std::byte* src = cloud.column_bytes(f).data();
      for (std::size_t i = r.begin(); i != r.end(); ++i) std::memcpy(dst + i * step + off, src + i * bpp, bpp);
      off += bpp;
    }
  });
}

void append_compressed(std::string& out, const PointCloud& cloud) {
  std::size_t raw = 0;
  for (std::size_t f = 0; f < cloud.fields().size(); ++f) raw += cloud.column_bytes(f).size();
  if (raw > std::numeric_limits<std::uint32_t>::max())
    throw PcdError("cannot write binary_compressed: " + std::to_string(raw) +
                   " bytes of data exceed the format's 4 GiB limit (use binary)");
  auto field_major = std::make_unique_for_overwrite<std::byte[]>(raw ? raw : 1);
  std::size_t off = 0;
  for (std::size_t f = 0; f < cloud.fields().size(); ++f) {
    const auto col = cloud.column_bytes(f);
    if (!col.empty()) std::memcpy(field_major.get() + off, col.data(), col.size());
    off += col.size();
  }
  // LZF expands incompressible data by at most one byte in 32; leave room for that.
  const std::size_t capacity = raw + raw / 16 + 64;
  const std::size_t start = out.size();
  out.resize(start + 8 + capacity);
  unsigned compressed = 0;
  if (raw != 0) {
    compressed = lzf_compress(field_major.get(), static_cast<unsigned>(raw), out.data() + start + 8,
                              static_cast<unsigned>(std::min<std::size_t>(capacity, std::numeric_limits<unsigned>::max())));
    if (compressed == 0) throw PcdError("cannot write binary_compressed: LZF compression failed");
  }
  const std::uint32_t sizes[2] = {compressed, static_cast<std::uint32_t>(raw)};
  std::memcpy(out.data() + start, sizes, 8);
  out.resize(start + 8 + compressed);
}

template <class T> void append_value(std::string& out, const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  append_number(out, v);
}

void append_scalar(std::string& out, ScalarType t, const std::byte* p) {
  visit_scalar_type(t, [&]<class T>(T) { append_value<T>(out, p); });
}

void append_ascii(std::string& out, const PointCloud& cloud) {
  // Blocks are formatted in parallel and joined in order.
  constexpr std::size_t kBlock = 1 << 14;
  const std::size_t blocks = (cloud.size() + kBlock - 1) / kBlock;
  std::vector<std::string> text(blocks);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    std::string& s = text[b];
    const std::size_t end = std::min(cloud.size(), (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < end; ++i) {
      for (std::size_t f = 0; f < cloud.fields().size(); ++f) {
        const Field& field = cloud.fields()[f];
        const std::byte* p = cloud.column_bytes(f).data() + i * field.bytes_per_point();
        for (std::uint32_t k = 0; k < field.count; ++k, p += size_of(field.type)) {
          if (f != 0 || k != 0) s += ' ';
          append_scalar(s, field.type, p);
        }
      }
      s += '\n';
    }
  });
  std::size_t total = out.size();
  for (const auto& s : text) total += s.size();
  out.reserve(total);
  for (const auto& s : text) out += s;
}

}  // namespace

std::string encode_pcd(const PointCloud& cloud, PcdData data, int threads) {
  std::string out = make_header(cloud, data);
  auto encode = [&] {
    switch (data) {
      case PcdData::Ascii: append_ascii(out, cloud); break;
      case PcdData::Binary: append_binary(out, cloud); break;
      case PcdData::BinaryCompressed: append_compressed(out, cloud); break;
    }
  };
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(encode);
  } else {
    encode();
  }
  return out;
}

void write_pcd(const std::string& path, const PointCloud& cloud, PcdData data, int threads) {
  const std::string bytes = encode_pcd(cloud, data, threads);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!f) throw PcdError(path + ": cannot open for writing: " + std::strerror(errno));
  if (std::fwrite(bytes.data(), 1, bytes.size(), f.get()) != bytes.size() || std::fflush(f.get()) != 0)
    throw PcdError(path + ": write failed: " + std::strerror(errno));
}

}  // namespace ndtloc::io
