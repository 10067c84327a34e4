// 64-bit FNV-1a, the hash of task sources (tables) and of data-set arrays (manifests).
#pragma once

#include <cstdint>
#include <string_view>

namespace maherp::runtime {

inline constexpr std::uint64_t fnv1a64_offset_basis = 0xcbf29ce484222325ULL;
inline constexpr std::uint64_t fnv1a64_prime = 0x100000001b3ULL;

// FNV-1a of bytes, continuing from `hash` (the offset basis by default): for each byte,
// hash = (hash xor byte) * prime, modulo 2^64.
constexpr std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t hash = fnv1a64_offset_basis) {
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= fnv1a64_prime;
  }
  return hash;
}

}  // namespace maherp::runtime
