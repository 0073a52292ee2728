#pragma once
// 64-bit FNV-1a, the one hash behind every identity biotrack writes (a tuning problem's hash, a
// campaign's config hash, the digest of the files a config reads, a campaign key's stream).
// Not cryptographic: it tells two texts apart, it does not resist a forger.

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace biotrack {

inline constexpr std::uint64_t kFnv1aOffset = 0xcbf29ce484222325ULL;  // 14695981039346656037
inline constexpr std::uint64_t kFnv1aPrime = 0x100000001b3ULL;

/// FNV-1a of s, continuing from h (the offset basis to start).
constexpr std::uint64_t Fnv1a(std::string_view s, std::uint64_t h = kFnv1aOffset) {
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= kFnv1aPrime;
  }
  return h;
}

/// The 16 lower-case hex digits of h.
inline std::string Hex16(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace biotrack
