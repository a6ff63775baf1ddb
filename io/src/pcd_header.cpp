// PCD header: the text lines up to and including DATA.
#include <charconv>
#include <string>

#include "ndtloc/io/pcd.hpp"
#include "text_scan.hpp"

namespace ndtloc::io {

std::string_view to_string(PcdData data) {
  switch (data) {
    case PcdData::Ascii: return "ascii";
    case PcdData::Binary: return "binary";
    case PcdData::BinaryCompressed: return "binary_compressed";
  }
  return "?";
}

std::optional<PcdData> parse_pcd_data(std::string_view s) {
  if (s == "ascii") return PcdData::Ascii;
  if (s == "binary") return PcdData::Binary;
  if (s == "binary_compressed") return PcdData::BinaryCompressed;
  return std::nullopt;
}

char pcd_type_letter(ScalarType t) { return is_floating(t) ? 'F' : is_signed(t) ? 'I' : 'U'; }

std::size_t PcdHeader::point_step() const {
  std::size_t step = 0;
  for (const Field& f : fields) step += f.bytes_per_point();
  return step;
}

namespace {

[[noreturn]] void fail(std::string_view name, std::size_t line, const std::string& what) {
  throw PcdError(std::string(name) + ": line " + std::to_string(line) + ": " + what);
}

std::optional<ScalarType> scalar_type(char type, std::size_t size) {
  switch (type) {
    case 'F': return size == 4 ? ScalarType::Float32 : size == 8 ? ScalarType::Float64 : std::optional<ScalarType>{};
    case 'I':
      switch (size) {
        case 1: return ScalarType::Int8;
        case 2: return ScalarType::Int16;
        case 4: return ScalarType::Int32;
        case 8: return ScalarType::Int64;
      }
      break;
    case 'U':
      switch (size) {
        case 1: return ScalarType::UInt8;
        case 2: return ScalarType::UInt16;
        case 4: return ScalarType::UInt32;
        case 8: return ScalarType::UInt64;
      }
      break;
  }
  return std::nullopt;
}

template <class T> T parse_number(std::string_view tok, std::string_view name, std::size_t line, std::string_view key) {
  T v{};
  const auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  if (ec != std::errc{} || end != tok.data() + tok.size())
    fail(name, line, std::string(key) + ": '" + std::string(tok) + "' is not a valid number");
  return v;
}

}  // namespace

PcdHeader parse_pcd_header(std::span<const std::byte> bytes, std::string_view name) {
  const char* const begin = reinterpret_cast<const char*>(bytes.data());
  const char* const end = begin + bytes.size();

  PcdHeader h;
  std::vector<std::string_view> names, sizes, types, counts;
  std::optional<std::size_t> width, height, points;
  bool seen_version = false;
  std::vector<std::string_view> tokens;

  const char* p = begin;
  std::size_t line = 0;
  while (p < end) {
    ++line;
    const char* eol = find_line_end(p, end);
    const char* next = eol < end ? eol + 1 : end;
    split_whitespace(std::string_view(p, eol - p), tokens);
    p = next;
    if (tokens.empty() || tokens[0].front() == '#') continue;

    const std::string_view key = tokens[0];
    const std::span<const std::string_view> args(tokens.data() + 1, tokens.size() - 1);
    auto once = [&](bool seen) {
      if (seen) fail(name, line, std::string(key) + " given twice");
    };
    auto list = [&](std::vector<std::string_view>& dst) {
      once(!dst.empty());
      if (args.empty()) fail(name, line, std::string(key) + " has no values");
      dst.assign(args.begin(), args.end());
    };
    auto single = [&](std::optional<std::size_t>& dst) {
      once(dst.has_value());
      if (args.size() != 1) fail(name, line, std::string(key) + " needs exactly one value");
      dst = parse_number<std::size_t>(args[0], name, line, key);
    };

    if (key == "VERSION") {
      once(seen_version);
      seen_version = true;
      if (args.size() != 1) fail(name, line, "VERSION needs exactly one value");
      static constexpr std::string_view known[] = {".5", ".6", ".7", "0.5", "0.6", "0.7"};
      bool ok = false;
      for (auto k : known) ok = ok || args[0] == k;
      if (!ok) fail(name, line, "unsupported VERSION '" + std::string(args[0]) + "' (known: .5, .6, .7)");
      h.version = std::string(args[0]);
    } else if (key == "FIELDS" || key == "COLUMNS") {
      list(names);
    } else if (key == "SIZE") {
      list(sizes);
    } else if (key == "TYPE") {
      list(types);
    } else if (key == "COUNT") {
      list(counts);
    } else if (key == "WIDTH") {
      single(width);
    } else if (key == "HEIGHT") {
      single(height);
    } else if (key == "POINTS") {
      single(points);
    } else if (key == "VIEWPOINT") {
      once(h.has_viewpoint);
      if (args.size() != 7) fail(name, line, "VIEWPOINT needs 7 values (tx ty tz qw qx qy qz)");
      for (int i = 0; i < 3; ++i) h.viewpoint.origin[i] = parse_number<double>(args[i], name, line, key);
      for (int i = 0; i < 4; ++i) h.viewpoint.orientation[i] = parse_number<double>(args[3 + i], name, line, key);
      h.has_viewpoint = true;
    } else if (key == "DATA") {
      if (args.size() != 1) fail(name, line, "DATA needs exactly one value");
      const auto data = parse_pcd_data(args[0]);
      if (!data) fail(name, line, "unknown DATA '" + std::string(args[0]) + "' (ascii, binary or binary_compressed)");
      h.data = *data;
      h.data_line = line;
      h.data_offset = static_cast<std::size_t>(next - begin);
      // Every line before DATA is known now: check that they agree.
      if (names.empty()) fail(name, line, "FIELDS missing before DATA");
      if (sizes.empty()) fail(name, line, "SIZE missing before DATA");
      if (types.empty()) fail(name, line, "TYPE missing before DATA");
      const std::size_t n = names.size();
      if (sizes.size() != n)
        fail(name, line, "SIZE has " + std::to_string(sizes.size()) + " values, FIELDS has " + std::to_string(n));
      if (types.size() != n)
        fail(name, line, "TYPE has " + std::to_string(types.size()) + " values, FIELDS has " + std::to_string(n));
      if (!counts.empty() && counts.size() != n)
        fail(name, line, "COUNT has " + std::to_string(counts.size()) + " values, FIELDS has " + std::to_string(n));
      for (std::size_t i = 0; i < n; ++i) {
        const auto size = parse_number<std::size_t>(sizes[i], name, line, "SIZE");
        if (types[i].size() != 1) fail(name, line, "TYPE '" + std::string(types[i]) + "' is not one of I, U, F");
        const auto type = scalar_type(types[i][0], size);
        if (!type)
          fail(name, line, "field '" + std::string(names[i]) + "': TYPE " + std::string(types[i]) + " with SIZE " +
                               std::to_string(size) + " is not a valid combination");
        const auto count = counts.empty() ? 1u : parse_number<std::uint32_t>(counts[i], name, line, "COUNT");
        if (count == 0) fail(name, line, "field '" + std::string(names[i]) + "' has COUNT 0");
        if (names[i] != "_")  // PCL names padding fields "_", possibly several of them
          for (std::size_t j = 0; j < i; ++j)
            if (names[j] == names[i]) fail(name, line, "field '" + std::string(names[i]) + "' appears twice in FIELDS");
        h.fields.push_back(Field{std::string(names[i]), *type, count});
      }
      if (!width && !points) fail(name, line, "neither WIDTH nor POINTS given");
      h.width = width.value_or(*points);
      h.height = height.value_or(1);
      if (h.width != 0 && h.height > SIZE_MAX / h.width) fail(name, line, "WIDTH * HEIGHT overflows");
      h.points = points.value_or(h.width * h.height);
      if (h.points != h.width * h.height)
        fail(name, line,
             "POINTS " + std::to_string(h.points) + " is not WIDTH * HEIGHT = " + std::to_string(h.width) + " * " +
                 std::to_string(h.height));
      if (!seen_version) h.version = ".7";
      return h;
    } else {
      fail(name, line, "unknown header line '" + std::string(key) + "'");
    }
  }
  throw PcdError(std::string(name) + ": no DATA line after " + std::to_string(line) +
                 " header lines (not a PCD file, or truncated)");
}

}  // namespace ndtloc::io
