#include "lzf.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

namespace bml::dataset {
namespace {

// LZF's limits: literal runs of 1-32 bytes; back-references 3-264 bytes long, 1-8192 back.
constexpr size_t kMaxLiteral = 32;
constexpr size_t kMinMatch = 3;
constexpr size_t kMaxMatch = 264;
constexpr size_t kMaxOffset = 8192;
constexpr int kHashBits = 14;
// Positions without a match before the search starts stepping over bytes.
constexpr int kAccelerationLog = 6;

uint32_t load24(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v & 0xffffffu;
}

uint32_t hash24(uint32_t v) {
  return (v * 2654435761u) >> (32 - kHashBits);
}

// Bytes equal at a and b from `from` up to `limit`.
size_t match_length(const uint8_t* a, const uint8_t* b, size_t from, size_t limit) {
  size_t len = from;
  while (len + 8 <= limit) {
    uint64_t x, y;
    std::memcpy(&x, a + len, 8);
    std::memcpy(&y, b + len, 8);
    if (const uint64_t d = x ^ y) return len + static_cast<size_t>(__builtin_ctzll(d)) / 8;
    len += 8;
  }
  while (len < limit && a[len] == b[len]) ++len;
  return len;
}

}  // namespace

size_t lzf_compress(const uint8_t* in, size_t n, uint8_t* out, size_t capacity) {
  // Positions of the last 3-byte sequences seen; entries from earlier inputs are harmless, as
  // every candidate is checked against the bytes themselves.
  thread_local std::vector<uint32_t> table(size_t{1} << kHashBits, 0);
  const uint8_t* const end = in + n;
  uint8_t* op = out;
  uint8_t* const out_end = out + capacity;
  const uint8_t* literal = in;  // start of the bytes not yet written
  // The pending literals [literal, upto) as runs of at most 32 bytes.
  const auto flush = [&](const uint8_t* upto) {
    while (literal < upto) {
      const size_t len = std::min(kMaxLiteral, static_cast<size_t>(upto - literal));
      if (static_cast<size_t>(out_end - op) < len + 1) return false;
      *op++ = static_cast<uint8_t>(len - 1);
      std::memcpy(op, literal, len);
      op += len;
      literal += len;
    }
    return true;
  };
  size_t pos = 0, misses = 0;
  while (pos + 4 <= n) {
    const uint32_t v = load24(in + pos);
    uint32_t& slot = table[hash24(v)];
    const size_t cand = slot;
    slot = static_cast<uint32_t>(pos);
    if (cand < pos && pos - cand <= kMaxOffset && load24(in + cand) == v) {
      const size_t len = match_length(in + pos, in + cand, kMinMatch, std::min(kMaxMatch, n - pos));
      if (!flush(in + pos) || out_end - op < 3) return 0;
      // LLLooooo oooooooo (L = len - 2 below 7), or 111ooooo LLLLLLLL oooooooo.
      const size_t off = pos - cand - 1, code = len - 2;
      if (code < 7) {
        *op++ = static_cast<uint8_t>((off >> 8) + (code << 5));
      } else {
        *op++ = static_cast<uint8_t>((off >> 8) + (7 << 5));
        *op++ = static_cast<uint8_t>(code - 7);
      }
      *op++ = static_cast<uint8_t>(off & 0xff);
      pos += len;
      literal = in + pos;
      misses = 0;
      // The match's last position seeds the next search.
      if (pos + 3 <= n) table[hash24(load24(in + pos - 1))] = static_cast<uint32_t>(pos - 1);
      continue;
    }
    pos += 1 + (misses++ >> kAccelerationLog);
  }
  if (!flush(end)) return 0;
  return static_cast<size_t>(op - out);
}

}  // namespace bml::dataset
