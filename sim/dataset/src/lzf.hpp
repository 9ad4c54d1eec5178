#pragma once
// An LZF encoder (the format of liblzf, which PCD's binary_compressed holds) tuned for point
// fields: a 3-byte hash per position, matches of 3-264 bytes up to 8192 back, and after 64
// positions without a match the search steps further each time (as LZ4's acceleration), so
// incompressible float columns cost a fraction of a byte-by-byte search. Any LZF decoder
// (pcl::lzfDecompress) reads its output.
#include <cstddef>
#include <cstdint>

namespace bml::dataset {

// Compresses in[0, n) into out[0, capacity); the compressed size, or 0 when it does not fit.
// capacity >= n + n / 32 + 1 always fits. Thread-safe (a hash table per thread).
size_t lzf_compress(const uint8_t* in, size_t n, uint8_t* out, size_t capacity);

}  // namespace bml::dataset
