// An open-addressing hash from 64-bit cell keys (voxel_key) to indices into a flat vector: linear
// probing, at most half full, the home slot (key * golden) >> shift. Key and index share a slot, so a
// lookup touches one cache line. Built once; any number of threads look up without locks.
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "ndtloc/core/voxel_key.hpp"

namespace ndtloc {

class KeyIndex {
 public:
  struct Slot {
    std::uint64_t key;
    std::uint32_t value;
  };

  KeyIndex() = default;
  // keys[i] -> i. Throws std::invalid_argument ("<what> key given twice") for a key given twice.
  explicit KeyIndex(std::span<const std::uint64_t> keys, const char* what = "KeyIndex") {
    const std::size_t n = std::max<std::size_t>(16, std::bit_ceil(2 * keys.size()));
    shift_ = 64 - std::countr_zero(n);
    slots_.assign(n, {kNoVoxelKey, 0});
    for (std::size_t v = 0; v < keys.size(); ++v) {
      std::size_t s = home_slot(keys[v]);
      while (slots_[s].key != kNoVoxelKey) {
        if (slots_[s].key == keys[v]) throw std::invalid_argument(std::string(what) + " key given twice");
        s = (s + 1) & (n - 1);
      }
      slots_[s] = {keys[v], static_cast<std::uint32_t>(v)};
    }
  }

  // The index of `key`, or -1.
  std::int64_t find(std::uint64_t key) const {
    if (slots_.empty() || key == kNoVoxelKey) return -1;
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t s = home_slot(key);; s = (s + 1) & mask) {
      const Slot& slot = slots_[s];
      if (slot.key == key) return slot.value;
      if (slot.key == kNoVoxelKey) return -1;
    }
  }

  std::size_t memory_bytes() const { return slots_.capacity() * sizeof(Slot); }
  // What an index of this many keys takes at most (a power of two of slots at least twice the count).
  static std::size_t max_bytes(std::size_t keys) { return std::max<std::size_t>(16, 4 * keys) * sizeof(Slot); }

 private:
  std::size_t home_slot(std::uint64_t key) const { return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_); }
  std::vector<Slot> slots_;
  int shift_ = 63;
};

}  // namespace ndtloc
