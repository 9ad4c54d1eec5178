#include "bml/core/rng.hpp"

#include <Random123/philox.h>
#include <xxhash.h>

#include <cmath>

namespace bml {
namespace {

using Philox = r123::Philox4x32_R<10>;

Philox::ctr_type block_of(const uint32_t key_words[2], uint64_t sequence, uint64_t block) {
  Philox::ctr_type ctr = {{static_cast<uint32_t>(sequence), static_cast<uint32_t>(sequence >> 32),
                           static_cast<uint32_t>(block), static_cast<uint32_t>(block >> 32)}};
  Philox::key_type key = {{key_words[0], key_words[1]}};
  return Philox()(ctr, key);
}

uint32_t draw(const uint32_t key_words[2], uint64_t sequence, uint64_t k) {
  return block_of(key_words, sequence, k >> 2)[k & 3];
}

double to_unit(uint32_t hi, uint32_t lo) {
  const uint64_t bits = (static_cast<uint64_t>(hi) << 21) ^ (lo >> 11);
  return static_cast<double>(bits & ((uint64_t{1} << 53) - 1)) * 0x1.0p-53;
}

}  // namespace

uint64_t hash64(std::string_view bytes, uint64_t seed) {
  return XXH64(bytes.data(), bytes.size(), seed);
}

Stream::Stream(uint64_t seed, uint64_t sequence, std::string_view name)
    : seed_(seed), sequence_(sequence), name_(name) {
  const uint64_t h = hash64(name_, seed_);
  key_[0] = static_cast<uint32_t>(h);
  key_[1] = static_cast<uint32_t>(h >> 32);
}

Stream Stream::child(std::string_view child_name) const {
  return Stream(seed_, sequence_, name_ + "/" + std::string(child_name));
}

Stream Stream::sub(uint64_t index) const {
  // Mix the index into the sequence word so sub-streams never collide with each other.
  const uint64_t mixed = hash64(std::string_view(reinterpret_cast<const char*>(&index), sizeof index),
                                sequence_ ^ 0x9E3779B97F4A7C15ULL);
  Stream s(seed_, mixed, name_ + "#" + std::to_string(index));
  return s;
}

uint32_t Stream::bits_at(uint64_t k) const {
  return draw(key_, sequence_, k);
}

std::array<uint32_t, 4> Stream::block_at(uint64_t b) const {
  const auto words = block_of(key_, sequence_, b);
  return {words[0], words[1], words[2], words[3]};
}

double Stream::uniform_at(uint64_t k) const {
  return to_unit(bits_at(2 * k), bits_at(2 * k + 1));
}

uint32_t Stream::next_u32() {
  // Sequential draws reuse the current Philox block (4 words per evaluation).
  const uint64_t block = cursor_ >> 2;
  if (block != cached_block_) {
    const auto words = block_of(key_, sequence_, block);
    for (int i = 0; i < 4; ++i) cache_[i] = words[i];
    cached_block_ = block;
  }
  return cache_[cursor_++ & 3];
}

uint64_t Stream::next_u64() {
  const uint64_t hi = next_u32();
  return (hi << 32) | next_u32();
}

double Stream::uniform() {
  const uint32_t hi = next_u32();
  return to_unit(hi, next_u32());
}

double Stream::uniform(double lo, double hi) {
  return lo + (hi - lo) * uniform();
}

uint64_t Stream::below(uint64_t n) {
  // Rejection on the top multiple of n keeps the result unbiased.
  const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  uint64_t x = next_u64();
  while (x >= limit) x = next_u64();
  return x % n;
}

double Stream::normal() {
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace bml
