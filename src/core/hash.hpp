// SPDX-License-Identifier: GPL-3.0-or-later
// FNV-1a, 64-bit (Fowler, Noll, Vo): a stable, dependency-free hash of bytes, used where demcal
// needs to recognise its own data again (file-name keys of packings, the checksum trailer of files
// it writes, the records of the evaluation log's journal). Not a cryptographic hash.
#pragma once
#include <cstddef>
#include <cstdint>

namespace demcal {

inline constexpr std::uint64_t kFnv1aBasis = 1469598103934665603ull;

// Continues the hash `h` over n bytes at p (start with kFnv1aBasis).
inline std::uint64_t fnv1a(const void* p, std::size_t n, std::uint64_t h = kFnv1aBasis) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  return h;
}

}  // namespace demcal
