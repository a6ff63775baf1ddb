#include "ndtloc/io/compiled_map.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

#include <sys/mman.h>
#include <unistd.h>

#include "compression.hpp"
#include "ndtloc/io/mapped_file.hpp"

namespace ndtloc::io {

static_assert(std::endian::native == std::endian::little, "the compiled map is written as the machine holds it");

namespace {

constexpr char kMagic[8] = {'N', 'D', 'T', 'L', 'O', 'C', 'M', 'P'};
constexpr std::size_t kHeaderBytes = 160, kIndexEntryBytes = 64;

template <class T> void put(std::byte* at, const T& v) { std::memcpy(at, &v, sizeof v); }
template <class T> T get(const std::byte* at) {
  T v;
  std::memcpy(&v, at, sizeof v);
  return v;
}

void encode_voxel(const NdtVoxelRecord& r, std::byte* at) {
  put(at, r.key), put(at + 8, r.count);
  std::memcpy(at + 12, r.mean.data(), 24);
  std::memcpy(at + 36, r.covariance.data(), 72);  // column-major = row-major: the matrices are symmetric in shape
  std::memcpy(at + 108, r.inverse_covariance.data(), 72);
}
NdtVoxelRecord decode_voxel(const std::byte* at) {
  NdtVoxelRecord r;
  r.key = get<std::uint64_t>(at), r.count = get<std::uint32_t>(at + 8);
  std::memcpy(r.mean.data(), at + 12, 24);
  std::memcpy(r.covariance.data(), at + 36, 72);
  std::memcpy(r.inverse_covariance.data(), at + 108, 72);
  return r;
}

void check_settings(const CompiledMapSettings& s) {
  if (s.resolutions.empty() || s.resolutions.size() > kCompiledMapMaxLevels)
    throw std::invalid_argument("a compiled map has 1 to 8 levels");
  if (!(s.tile_x > 0) || !(s.tile_y > 0) || !std::isfinite(s.tile_x) || !std::isfinite(s.tile_y))
    throw std::invalid_argument("tile sizes must be positive");
  for (std::size_t i = 0; i < s.resolutions.size(); ++i) {
    const double r = s.resolutions[i];
    if (!(r > 0) || !std::isfinite(r)) throw std::invalid_argument("resolutions must be positive");
    if (i > 0 && !(r < s.resolutions[i - 1])) throw std::invalid_argument("resolutions must be coarsest first, each once");
    for (const double t : {s.tile_x, s.tile_y}) {
      const double k = t / r;
      if (std::abs(k - std::round(k)) > 1e-9 * k)
        throw std::invalid_argument("the tile size " + std::to_string(t) + " m is not a multiple of the resolution " +
                                    std::to_string(r) + " m: voxels would straddle tiles");
    }
  }
}

std::uint32_t crc_of(const std::byte* p, std::size_t n) { return crc32(std::span<const std::byte>(p, n)); }

}  // namespace

NdtMapOptions CompiledMapSettings::level_options(std::size_t level) const {
  NdtMapOptions o;
  o.resolution = resolutions.at(level);
  o.min_points = min_points;
  o.eigenvalue_ratio = eigenvalue_ratio;
  return o;
}

std::uint64_t CompiledTile::bytes(std::size_t levels) const {
  std::uint64_t n = 0;
  for (std::size_t l = 0; l < levels; ++l) n += voxels[l];
  return n * kCompiledVoxelBytes;
}

// ---------------------------------------------------------------------------------------------- writer

struct CompiledMapWriter::Impl {
  std::string path;
  CompiledMapSettings settings;
  std::ofstream out;
  std::uint64_t at = kHeaderBytes, points = 0;
  std::map<std::pair<std::int64_t, std::int64_t>, CompiledTile> tiles;
  std::vector<std::byte> buffer;
  bool finished = false;

  void write(const std::byte* p, std::size_t n) {
    out.write(reinterpret_cast<const char*>(p), static_cast<std::streamsize>(n));
    if (!out) throw std::runtime_error(path + ": write failed (disk full?)");
    at += n;
  }
  void take(CompiledTile t) {
    if (!tiles.emplace(std::pair{t.ix, t.iy}, t).second)
      throw std::invalid_argument(path + ": tile (" + std::to_string(t.ix) + ", " + std::to_string(t.iy) + ") given twice");
  }
};

CompiledMapWriter::CompiledMapWriter(const std::string& path, CompiledMapSettings settings) : impl_(std::make_unique<Impl>()) {
  check_settings(settings);
  impl_->path = path;
  impl_->settings = std::move(settings);
  impl_->out.open(path, std::ios::binary | std::ios::trunc);
  if (!impl_->out) throw std::runtime_error(path + ": cannot create");
  const std::vector<std::byte> zeros(kHeaderBytes);  // the header comes last; an unfinished file has no magic
  impl_->out.write(reinterpret_cast<const char*>(zeros.data()), kHeaderBytes);
}

CompiledMapWriter::~CompiledMapWriter() = default;

void CompiledMapWriter::add(std::int64_t ix, std::int64_t iy, std::span<const std::vector<NdtVoxelRecord>> levels,
                            std::uint32_t points) {
  Impl& w = *impl_;
  if (levels.size() != w.settings.resolutions.size()) throw std::invalid_argument(w.path + ": a tile needs every level");
  CompiledTile t;
  t.ix = ix, t.iy = iy, t.offset = w.at, t.points = points;
  std::size_t total = 0;
  for (std::size_t l = 0; l < levels.size(); ++l) {
    if (levels[l].size() > UINT32_MAX) throw std::invalid_argument(w.path + ": more than 2^32 voxels in a tile");
    t.voxels[l] = static_cast<std::uint32_t>(levels[l].size());
    total += levels[l].size();
  }
  w.buffer.resize(total * kCompiledVoxelBytes);
  std::byte* p = w.buffer.data();
  for (const auto& level : levels) {
    std::vector<const NdtVoxelRecord*> sorted;
    sorted.reserve(level.size());
    for (const auto& r : level) sorted.push_back(&r);
    std::sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->key < b->key; });
    for (const NdtVoxelRecord* r : sorted) encode_voxel(*r, p), p += kCompiledVoxelBytes;
  }
  t.crc = crc_of(w.buffer.data(), w.buffer.size());
  w.take(t);
  w.write(w.buffer.data(), w.buffer.size());
  w.points += points;
}

void CompiledMapWriter::add_block(const CompiledTile& tile, std::span<const std::byte> block) {
  Impl& w = *impl_;
  if (block.size() != tile.bytes(w.settings.resolutions.size())) throw std::invalid_argument(w.path + ": a block of the wrong size");
  CompiledTile t = tile;
  t.offset = w.at;
  w.take(t);
  w.write(block.data(), block.size());
  w.points += tile.points;
}

void CompiledMapWriter::finish() {
  Impl& w = *impl_;
  const CompiledMapSettings& s = w.settings;
  std::vector<std::byte> index(w.tiles.size() * kIndexEntryBytes);
  std::byte* p = index.data();
  for (const auto& [cell, t] : w.tiles) {
    put(p, t.ix), put(p + 8, t.iy), put(p + 16, t.offset);
    for (std::size_t l = 0; l < kCompiledMapMaxLevels; ++l) put(p + 24 + 4 * l, t.voxels[l]);
    put(p + 56, t.crc), put(p + 60, t.points);
    p += kIndexEntryBytes;
  }
  const std::uint64_t index_offset = w.at;
  w.write(index.data(), index.size());
  std::byte h[kHeaderBytes] = {};
  std::memcpy(h, kMagic, 8);
  put(h + 8, kCompiledMapVersion), put(h + 12, static_cast<std::uint32_t>(kHeaderBytes));
  put(h + 16, s.tile_x), put(h + 24, s.tile_y);
  put(h + 32, static_cast<std::uint32_t>(s.resolutions.size())), put(h + 36, s.min_points);
  put(h + 40, s.eigenvalue_ratio);
  for (std::size_t l = 0; l < s.resolutions.size(); ++l) put(h + 48 + 8 * l, s.resolutions[l]);
  put(h + 112, static_cast<std::uint64_t>(w.tiles.size())), put(h + 120, index_offset);
  put(h + 128, crc_of(index.data(), index.size()));
  put(h + 136, w.points), put(h + 144, w.at);
  put(h + 156, crc_of(h, 156));
  w.out.seekp(0);
  w.out.write(reinterpret_cast<const char*>(h), kHeaderBytes);
  w.out.flush();
  if (!w.out) throw std::runtime_error(w.path + ": write failed (disk full?)");
  w.out.close();
  w.finished = true;
}

// ---------------------------------------------------------------------------------------------- reader

struct CompiledMap::Impl {
  MappedFile file;
  CompiledMapSettings settings;
  std::vector<CompiledTile> tiles;
  std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> cells;
  std::uint64_t points = 0;
  explicit Impl(const std::string& path) : file(path, false) {}
  [[noreturn]] void fail(const std::string& why) const { throw std::runtime_error(file.path() + ": " + why); }
  // A tile's block in the mapping, unchecked.
  std::span<const std::byte> bytes_of(const CompiledTile& t) const {
    return file.bytes().subspan(t.offset, t.bytes(settings.resolutions.size()));
  }
};

CompiledMap::CompiledMap(const std::string& path) : impl_(std::make_unique<Impl>(path)) {
  Impl& m = *impl_;
  const std::span<const std::byte> b = m.file.bytes();
  if (b.size() < kHeaderBytes || std::memcmp(b.data(), kMagic, 8) != 0)
    m.fail("not a compiled NDT map (no NDTLOCMP header; an unfinished compile leaves none)");
  const std::byte* h = b.data();
  if (get<std::uint32_t>(h + 156) != crc_of(h, 156)) m.fail("the header's checksum is wrong (a damaged file)");
  const auto version = get<std::uint32_t>(h + 8);
  if (version != kCompiledMapVersion)
    m.fail("compiled map version " + std::to_string(version) + ", this ndtloc reads version " + std::to_string(kCompiledMapVersion) +
           " (compile the map again)");
  if (get<std::uint64_t>(h + 144) != b.size())
    m.fail("is " + std::to_string(b.size()) + " bytes, its header says " + std::to_string(get<std::uint64_t>(h + 144)) +
           " (truncated?)");
  CompiledMapSettings& s = m.settings;
  s.tile_x = get<double>(h + 16), s.tile_y = get<double>(h + 24);
  const auto levels = get<std::uint32_t>(h + 32);
  s.min_points = get<std::uint32_t>(h + 36);
  s.eigenvalue_ratio = get<double>(h + 40);
  if (levels < 1 || levels > kCompiledMapMaxLevels) m.fail(std::to_string(levels) + " levels");
  for (std::uint32_t l = 0; l < levels; ++l) s.resolutions.push_back(get<double>(h + 48 + 8 * l));
  try {
    check_settings(s);
  } catch (const std::invalid_argument& e) {
    m.fail(e.what());
  }
  const auto count = get<std::uint64_t>(h + 112), index_offset = get<std::uint64_t>(h + 120);
  if (index_offset < kHeaderBytes || index_offset > b.size() || count > (b.size() - index_offset) / kIndexEntryBytes ||
      index_offset + count * kIndexEntryBytes != b.size())
    m.fail("the index does not fit the file");
  const std::byte* p = b.data() + index_offset;
  if (crc_of(p, count * kIndexEntryBytes) != get<std::uint32_t>(h + 128)) m.fail("the index's checksum is wrong (a damaged file)");
  m.points = get<std::uint64_t>(h + 136);
  m.tiles.resize(count);
  for (std::size_t i = 0; i < count; ++i, p += kIndexEntryBytes) {
    CompiledTile& t = m.tiles[i];
    t.ix = get<std::int64_t>(p), t.iy = get<std::int64_t>(p + 8), t.offset = get<std::uint64_t>(p + 16);
    for (std::size_t l = 0; l < kCompiledMapMaxLevels; ++l) t.voxels[l] = get<std::uint32_t>(p + 24 + 4 * l);
    t.crc = get<std::uint32_t>(p + 56), t.points = get<std::uint32_t>(p + 60);
    if (t.offset < kHeaderBytes || t.offset > index_offset || t.bytes(levels) > index_offset - t.offset)
      m.fail("tile (" + std::to_string(t.ix) + ", " + std::to_string(t.iy) + ") lies outside the file");
    if (!m.cells.emplace(std::pair{t.ix, t.iy}, i).second)
      m.fail("tile (" + std::to_string(t.ix) + ", " + std::to_string(t.iy) + ") is in the index twice");
  }
}

CompiledMap::~CompiledMap() = default;
CompiledMap::CompiledMap(CompiledMap&&) noexcept = default;
CompiledMap& CompiledMap::operator=(CompiledMap&&) noexcept = default;

const std::string& CompiledMap::path() const { return impl_->file.path(); }
const CompiledMapSettings& CompiledMap::settings() const { return impl_->settings; }
const std::vector<CompiledTile>& CompiledMap::tiles() const { return impl_->tiles; }
std::uint64_t CompiledMap::points() const { return impl_->points; }

std::int64_t CompiledMap::find(std::int64_t ix, std::int64_t iy) const {
  const auto it = impl_->cells.find({ix, iy});
  return it == impl_->cells.end() ? -1 : static_cast<std::int64_t>(it->second);
}

std::span<const std::byte> CompiledMap::block(std::size_t i) const {
  const CompiledTile& t = impl_->tiles.at(i);
  const std::span<const std::byte> b = impl_->bytes_of(t);
  if (crc_of(b.data(), b.size()) != t.crc)
    impl_->fail("tile (" + std::to_string(t.ix) + ", " + std::to_string(t.iy) + "): its checksum is wrong (a damaged file)");
  return b;
}

std::vector<std::vector<NdtVoxelRecord>> CompiledMap::read(std::size_t i) const {
  std::vector<std::vector<NdtVoxelRecord>> levels(impl_->settings.resolutions.size());
  append(i, levels);
  return levels;
}

void CompiledMap::append(std::size_t i, std::vector<std::vector<NdtVoxelRecord>>& levels, bool verify) const {
  const CompiledTile& t = impl_->tiles.at(i);
  const std::span<const std::byte> b = verify ? block(i) : impl_->bytes_of(t);
  levels.resize(impl_->settings.resolutions.size());
  const std::byte* p = b.data();
  for (std::size_t l = 0; l < levels.size(); ++l)
    for (std::uint32_t v = 0; v < t.voxels[l]; ++v, p += kCompiledVoxelBytes) levels[l].push_back(decode_voxel(p));
}

void CompiledMap::release(std::size_t i) const {
  const std::span<const std::byte> b = impl_->bytes_of(impl_->tiles.at(i));
  // Whole pages inside the block only: a neighbour sharing a page keeps it.
  static const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  const auto begin = (reinterpret_cast<std::uintptr_t>(b.data()) + page - 1) & ~(page - 1);
  const auto end = reinterpret_cast<std::uintptr_t>(b.data() + b.size()) & ~(page - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_DONTNEED);
}

bool is_compiled_map(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char m[8] = {};
  in.read(m, 8);
  return in && std::memcmp(m, kMagic, 8) == 0;
}

std::vector<NdtMap> read_compiled_levels(const CompiledMap& map) {
  const std::size_t n = map.settings().resolutions.size();
  std::vector<std::vector<NdtVoxelRecord>> all(n);
  for (std::size_t i = 0; i < map.tiles().size(); ++i) {
    auto levels = map.read(i);
    for (std::size_t l = 0; l < n; ++l) all[l].insert(all[l].end(), levels[l].begin(), levels[l].end());
  }
  std::vector<NdtMap> maps;
  for (std::size_t l = 0; l < n; ++l) maps.push_back(NdtMap::from_records(std::move(all[l]), map.settings().level_options(l)));
  return maps;
}

}  // namespace ndtloc::io
