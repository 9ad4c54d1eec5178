#pragma once
// All windows of a split in memory, loaded in parallel (oneTBB), with an optional on-disk cache of
// the preprocessed windows, and batch assembly into contiguous float buffers that LibTorch can wrap
// with torch::from_blob(data.data(), shape) without copying.
//
// Cache layout: CACHE_DIR/<key>/seq_NNNNNN.npz, one archive per sequence, <key> = 16 hex digits of
// the SHA-256 of cache_key_text() (the dataset's manifest.json, which checksums every file, plus
// every option that shapes a window). Another dataset or other options give another key, so stale
// windows are never read; each archive also stores the full key text and is checked against it.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "bml/capture/window_dataset.hpp"

namespace bml::capture {

// A C-order float tensor.
struct FloatTensor {
  std::vector<float> data;
  std::vector<int64_t> shape;
};

// Windows stacked along a leading batch axis B; frames as in window_dataset.hpp.
struct Batch {
  std::vector<size_t> windows;       // cache window indices, in batch order
  FloatTensor points;                // (B, T, N, 3) centred sensor frame
  FloatTensor valid;                 // (B, T) 1 = real frame, 0 = placeholder
  FloatTensor padded;                // (B, T) 1 = past the sequence end
  FloatTensor offset;                // (B, T, 3) sensor frame
  FloatTensor joints;                // (B, T, 24, 3) centred sensor frame
  FloatTensor poses;                 // (B, T, 24, 3) SMPL axis-angle, root sensor-aligned
  FloatTensor trans;                 // (B, T, 3) SMPL body frame
  FloatTensor betas;                 // (B, 10)
  FloatTensor occlusion;             // (B, T)
  std::vector<FloatTensor> targets;  // per level, coarse first: (B, M_l, 24, 9)
};

// Stacks windows[indices[0..B-1]]; std::invalid_argument for an index out of range or windows of
// different shapes.
Batch assemble_batch(const std::vector<Window>& windows, const std::vector<size_t>& indices);

struct CacheOptions {
  std::filesystem::path dir;  // cache root; empty = no on-disk cache
  int threads = 0;            // loading threads; 0 = oneTBB's default
};

struct CacheStats {
  size_t sequences = 0, hits = 0, misses = 0, windows = 0;
  double seconds = 0;  // wall time of the load
};

// The identity of a dataset's preprocessed windows: format version, manifest.json, options.
std::string cache_key_text(const WindowDataset& dataset);
// 16 hex digits of its SHA-256: the cache subdirectory.
std::string cache_key(const WindowDataset& dataset);

class WindowCache {
 public:
  // Loads every window of the dataset's split: from the cache when its archive is there and matches,
  // otherwise from the dataset (then written to the cache, atomically). An unreadable cache archive
  // is a miss and is rewritten. The bytes do not depend on `threads`.
  explicit WindowCache(const WindowDataset& dataset, const CacheOptions& options = {});

  // In the order of dataset.windows().
  const std::vector<Window>& windows() const { return windows_; }
  size_t size() const { return windows_.size(); }
  const CacheStats& stats() const { return stats_; }

  Batch batch(const std::vector<size_t>& indices) const { return assemble_batch(windows_, indices); }
  // The window indices of each batch of an epoch: the windows whose visible_fraction is at least
  // min_visible (0: all), shuffled by epoch_order(their count, seed, epoch), in chunks of
  // batch_size; a last, smaller chunk is kept unless drop_last.
  std::vector<std::vector<size_t>> epoch_batches(uint64_t epoch, size_t batch_size, bool drop_last = false,
                                                 double min_visible = 0.0) const;
  // How many windows epoch_batches keeps for min_visible.
  size_t count_visible(double min_visible) const;

 private:
  std::vector<Window> windows_;
  CacheStats stats_;
  uint64_t seed_ = 0;
};

}  // namespace bml::capture
