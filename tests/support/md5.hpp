// MD5 (RFC 1321), for checking decoded arrays against the Ouster SDK's digests. Tests only.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace ndtloc::testing {

std::string md5_hex(std::span<const std::byte> data);

template <class T> std::string md5_hex_of(const std::vector<T>& v) { return md5_hex(std::as_bytes(std::span(v))); }

}  // namespace ndtloc::testing
