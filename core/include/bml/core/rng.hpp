#pragma once
// Deterministic, counter-based random streams (Philox4x32-10, Random123).
//
// Scheme: a stream is named by (seed, sequence index, stream name). Its key is
// XXH64(name, seed) split into two 32-bit words; its counter is
// (sequence lo, sequence hi, block lo, block hi). Draw k of a stream comes from
// block k/4, word k%4. Nothing depends on threads or scheduling: any draw can be
// computed directly from its index (Stream::at), and the sequential API is just
// a cursor over the same numbers. Child streams derive their name as
// "parent/child" and keep the sequence index, e.g. "noise/range".
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace bml {

class Stream {
 public:
  Stream(uint64_t seed, uint64_t sequence, std::string_view name);

  // A stream independent of this one: same seed and sequence, name "this/child".
  Stream child(std::string_view child_name) const;
  // A stream for a sub-index (e.g. frame, ray): same name, sequence mixed with index.
  Stream sub(uint64_t index) const;

  // 32 random bits of draw k, without moving the cursor.
  uint32_t bits_at(uint64_t k) const;
  // Draws 4b .. 4b + 3 at once (one Philox evaluation), without moving the cursor.
  std::array<uint32_t, 4> block_at(uint64_t b) const;
  // Uniform [0, 1) double from draws 2k and 2k+1 (53 bits), without moving the cursor.
  double uniform_at(uint64_t k) const;

  uint32_t next_u32();
  uint64_t next_u64();
  // Uniform in [0, 1).
  double uniform();
  // Uniform in [lo, hi).
  double uniform(double lo, double hi);
  // Unbiased integer in [0, n), n > 0.
  uint64_t below(uint64_t n);
  // Standard normal (Box-Muller on two uniforms; portable, no std:: distributions).
  double normal();
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  bool bernoulli(double p) { return uniform() < p; }

  uint64_t seed() const { return seed_; }
  uint64_t sequence() const { return sequence_; }
  const std::string& name() const { return name_; }
  uint64_t position() const { return cursor_; }

 private:
  uint64_t seed_;
  uint64_t sequence_;
  std::string name_;
  uint32_t key_[2];
  uint64_t cursor_ = 0;
  uint64_t cached_block_ = UINT64_MAX;
  uint32_t cache_[4] = {};
};

// XXH64 of bytes with a seed; the stable hash behind stream keys.
uint64_t hash64(std::string_view bytes, uint64_t seed = 0);

}  // namespace bml
