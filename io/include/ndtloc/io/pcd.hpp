// PCD (Point Cloud Data) files as PCL reads and writes them: VERSION .5/.6/.7, any FIELDS/SIZE/TYPE/COUNT,
// DATA ascii | binary | binary_compressed (LZF), organized clouds and VIEWPOINT.
//
// Malformed input throws PcdError, whose message names the file, the line (header, ascii) or byte offset
// (binary) and what was wrong. The reader never reads outside the bytes it was given.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "ndtloc/core/point_cloud.hpp"

namespace ndtloc::io {

enum class PcdData { Ascii, Binary, BinaryCompressed };
std::string_view to_string(PcdData data);               // "ascii", "binary", "binary_compressed"
std::optional<PcdData> parse_pcd_data(std::string_view);  // inverse of to_string
// The TYPE letter PCD writes for a scalar type: 'F', 'I' or 'U'.
char pcd_type_letter(ScalarType t);

struct PcdHeader {
  std::string version;  // as written: ".7", "0.7", ".5", ...
  std::vector<Field> fields;
  std::size_t width = 0;
  std::size_t height = 0;
  std::size_t points = 0;
  Viewpoint viewpoint;
  bool has_viewpoint = false;
  PcdData data = PcdData::Binary;
  std::size_t data_offset = 0;  // first byte after the DATA line
  std::size_t data_line = 0;    // 1-based line number of the DATA line

  std::size_t point_step() const;  // bytes per point in DATA binary
};

class PcdError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class NonFinite { Keep, Drop };

struct PcdReadOptions {
  NonFinite non_finite = NonFinite::Keep;  // Drop removes points with a NaN/Inf x, y or z (unorganizing the cloud)
  int threads = 0;                         // 0: all cores
};

PcdHeader parse_pcd_header(std::span<const std::byte> bytes, std::string_view name);
PointCloud parse_pcd(std::span<const std::byte> bytes, std::string_view name, const PcdReadOptions& options = {},
                     PcdHeader* header = nullptr);

PcdHeader read_pcd_header(const std::string& path);
PointCloud read_pcd(const std::string& path, const PcdReadOptions& options = {}, PcdHeader* header = nullptr);

// Every field, the viewpoint and the organization are kept; binary encodings round-trip bit for bit,
// ascii writes the shortest text that reads back to the same value.
std::string encode_pcd(const PointCloud& cloud, PcdData data, int threads = 0);
void write_pcd(const std::string& path, const PointCloud& cloud, PcdData data, int threads = 0);

}  // namespace ndtloc::io
