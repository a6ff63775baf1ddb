// Small helpers for scanning text in a byte buffer without copying it.
#pragma once

#include <cstring>
#include <string_view>
#include <vector>

namespace ndtloc::io {

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// The '\n' ending the line that starts at p, or end.
inline const char* find_line_end(const char* p, const char* end) {
  const void* nl = std::memchr(p, '\n', static_cast<std::size_t>(end - p));
  return nl ? static_cast<const char*>(nl) : end;
}

inline const char* skip_blanks(const char* p, const char* end) {
  while (p < end && is_blank(*p)) ++p;
  return p;
}

// Splits a line at blanks into `out` (cleared first); the views point into `line`.
inline void split_whitespace(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  const char* p = line.data();
  const char* const end = p + line.size();
  while ((p = skip_blanks(p, end)) < end) {
    const char* q = p;
    while (q < end && !is_blank(*q)) ++q;
    out.emplace_back(p, static_cast<std::size_t>(q - p));
    p = q;
  }
}

}  // namespace ndtloc::io
