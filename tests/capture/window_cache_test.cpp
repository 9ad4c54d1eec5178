#include "bml/capture/window_cache.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <set>

#include "bml/bodies/body_model.hpp"
#include "bml/core/error.hpp"
#include "bml/core/npy.hpp"
#include "bml/sim/generator.hpp"
#include "bml/testsupport/generated_dataset.hpp"
#include "bml/testsupport/shared_data.hpp"
#include "bml/testsupport/window_checks.hpp"

namespace bml::capture {
namespace {
namespace fs = std::filesystem;

// A small real dataset from the generator: 3 sequences of 20 frames, some frames dropped.
const fs::path& dataset_dir() {
  static const fs::path dir = [] {
    sim::GeneratorConfig c = test::small_scenario(41, 3, 20, "vlp-16");
    c.dataset.val_fraction = 0;
    c.scene.subject.actions = {"walk"};
    c.scene.frame_drops.probability = 0.2;
    c.scene.frame_drops.mean_burst = 1;
    return test::generated_dataset(c, "window_cache_dataset");
  }();
  return dir;
}

// FK of the window's poses (root sensor-aligned) rotated by R_wb is the sensor-frame skeleton.
TEST(WindowCache, AlignedPosesReproduceSensorFrameJoints) {
  const WindowDataset d(dataset_dir(), [] {
    WindowOptions o;
    o.frames = o.levels.frames = 16;
    o.stride = 16;
    o.sampling.points = 64;
    return o;
  }());
  const auto body = bodies::open_body();
  for (size_t wi = 0; wi < d.size(); ++wi)
    test::expect_poses_reproduce_joints(d.load(wi), *body, "window " + std::to_string(wi));
}

WindowOptions options() {
  WindowOptions o;
  o.frames = o.levels.frames = 16;
  o.stride = 4;
  o.sampling.points = 128;
  o.sampling.method = SamplingMethod::kRandom;
  o.seed = 5;
  return o;
}

void expect_same(const std::vector<Window>& a, const std::vector<Window>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].sequence, b[i].sequence);
    EXPECT_EQ(a[i].start, b[i].start);
    ASSERT_EQ(a[i].points.size(), b[i].points.size());
    EXPECT_EQ(std::memcmp(a[i].points.data(), b[i].points.data(), a[i].points.size() * sizeof(float)), 0)
        << i;
    EXPECT_EQ(a[i].valid, b[i].valid);
    EXPECT_EQ(a[i].dropped, b[i].dropped);
    EXPECT_EQ(a[i].padded, b[i].padded);
    EXPECT_EQ(a[i].frame_index, b[i].frame_index);
    EXPECT_EQ(a[i].raw_points, b[i].raw_points);
    EXPECT_EQ(a[i].offset, b[i].offset);
    EXPECT_EQ(a[i].joints, b[i].joints);
    EXPECT_EQ(a[i].poses, b[i].poses);
    EXPECT_EQ(a[i].trans, b[i].trans);
    EXPECT_EQ(a[i].betas, b[i].betas);
    EXPECT_EQ(a[i].occlusion, b[i].occlusion);
    ASSERT_EQ(a[i].targets.size(), b[i].targets.size());
    for (size_t l = 0; l < a[i].targets.size(); ++l) EXPECT_EQ(a[i].targets[l], b[i].targets[l]);
  }
}

TEST(WindowCache, LoadsEveryWindowOfTheRealDatasetInOrder) {
  const WindowDataset d(dataset_dir(), options(), Split::kTrain);
  ASSERT_EQ(d.sequences().size(), 3u);
  const WindowCache cache(d);
  // 20 frames, T = 16, stride 4: starts 0 and 4 per sequence.
  ASSERT_EQ(cache.size(), 6u);
  ASSERT_EQ(d.size(), 6u);
  EXPECT_EQ(cache.stats().misses, 3u);
  EXPECT_EQ(cache.stats().hits, 0u);
  for (size_t i = 0; i < d.size(); ++i) {
    EXPECT_EQ(cache.windows()[i].sequence, d.sequences()[static_cast<size_t>(d.windows()[i].sequence)]);
    EXPECT_EQ(cache.windows()[i].start, d.windows()[i].start);
  }
  expect_same({cache.windows()[3]}, {d.load(3)});
  // Some frames of the generated data are dropped and have no points.
  int dropped = 0;
  for (const Window& w : cache.windows())
    for (int t = 0; t < 16; ++t) {
      dropped += w.dropped[t];
      if (w.dropped[t]) {
        EXPECT_EQ(w.valid[t], 0);
      }
      if (w.valid[t]) {
        EXPECT_GT(w.raw_points[t], 0);
      }
    }
  EXPECT_GT(dropped, 0);
}

TEST(WindowCache, SameBytesWhateverTheThreadCount) {
  const WindowDataset d(dataset_dir(), options());
  CacheOptions one, two;
  one.threads = 1;
  two.threads = 2;
  expect_same(WindowCache(d, one).windows(), WindowCache(d, two).windows());
}

TEST(WindowCache, HitEqualsFreshLoadAndOptionsChangeTheKey) {
  const fs::path root = bml::test::scratch_dir() / "cache";
  CacheOptions co;
  co.dir = root;
  const WindowDataset d(dataset_dir(), options());
  const WindowCache fresh(d, co);
  EXPECT_EQ(fresh.stats().misses, 3u);
  const fs::path key_dir = root / cache_key(d);
  EXPECT_TRUE(fs::is_regular_file(key_dir / "seq_000000.npz"));
  EXPECT_TRUE(fs::is_regular_file(key_dir / "key.txt"));

  const WindowCache hit(d, co);
  EXPECT_EQ(hit.stats().hits, 3u);
  EXPECT_EQ(hit.stats().misses, 0u);
  expect_same(fresh.windows(), hit.windows());

  // Another option, another key: nothing is read from the old entries.
  WindowOptions o = options();
  o.drop_fill = DropFill::kRepeatPrevious;
  const WindowDataset d2(dataset_dir(), o);
  EXPECT_NE(cache_key(d2), cache_key(d));
  const WindowCache changed(d2, co);
  EXPECT_EQ(changed.stats().misses, 3u);
  expect_same(changed.windows(), WindowCache(d2).windows());
  o = options();
  o.levels.handles_as_offsets = true;
  EXPECT_NE(cache_key(WindowDataset(dataset_dir(), o)), cache_key(d));
  o = options();
  o.seed = 6;
  EXPECT_NE(cache_key(WindowDataset(dataset_dir(), o)), cache_key(d));
  o = options();
  o.canonical_azimuth = true;
  EXPECT_NE(cache_key(WindowDataset(dataset_dir(), o)), cache_key(d));
  const WindowCache turned(WindowDataset(dataset_dir(), o), co);
  EXPECT_TRUE(turned.windows().front().canonical_azimuth);
  EXPECT_TRUE(WindowCache(WindowDataset(dataset_dir(), o), co).windows().front().canonical_azimuth);

  // An archive with another key (or a damaged one) is a miss and is rewritten.
  npy::Archive a = npy::load_npz(key_dir / "seq_000001.npz");
  a["key"].bytes.back() ^= 1;
  npy::save_npz(key_dir / "seq_000001.npz", a);
  std::string damaged = "not a zip";
  {
    std::ofstream out(key_dir / "seq_000002.npz", std::ios::binary | std::ios::trunc);
    out << damaged;
  }
  const WindowCache repaired(d, co);
  EXPECT_EQ(repaired.stats().hits, 1u);
  EXPECT_EQ(repaired.stats().misses, 2u);
  expect_same(fresh.windows(), repaired.windows());
  EXPECT_EQ(WindowCache(d, co).stats().hits, 3u);
}

TEST(WindowCache, BatchesAreContiguousStacks) {
  const WindowDataset d(dataset_dir(), options());
  const WindowCache cache(d);
  const std::vector<size_t> idx = {4, 1, 2};
  const Batch b = cache.batch(idx);
  EXPECT_EQ(b.points.shape, (std::vector<int64_t>{3, 16, 128, 3}));
  EXPECT_EQ(b.points.data.size(), 3u * 16 * 128 * 3);
  EXPECT_EQ(b.joints.shape, (std::vector<int64_t>{3, 16, 24, 3}));
  EXPECT_EQ(b.poses.shape, (std::vector<int64_t>{3, 16, 24, 3}));
  EXPECT_EQ(b.valid.shape, (std::vector<int64_t>{3, 16}));
  EXPECT_EQ(b.offset.shape, (std::vector<int64_t>{3, 16, 3}));
  // As many betas as the generator's motion.npz holds.
  const size_t nb = npy::load_npz(dataset_dir() / "seq_000000" / "motion.npz").at("betas").size();
  EXPECT_EQ(b.betas.shape, (std::vector<int64_t>{3, static_cast<int64_t>(nb)}));
  ASSERT_EQ(b.targets.size(), 3u);
  EXPECT_EQ(b.targets[0].shape, (std::vector<int64_t>{3, 4, 24, 9}));
  EXPECT_EQ(b.targets[2].shape, (std::vector<int64_t>{3, 16, 24, 9}));
  for (size_t k = 0; k < idx.size(); ++k) {
    const Window& w = cache.windows()[idx[k]];
    const size_t pn = w.points.size();
    EXPECT_EQ(std::vector<float>(b.points.data.begin() + static_cast<long>(k * pn),
                                 b.points.data.begin() + static_cast<long>((k + 1) * pn)),
              w.points);
    EXPECT_EQ(b.valid.data[k * 16 + 3], static_cast<float>(w.valid[3]));
    const Trajectory& m = w.targets[1];
    EXPECT_EQ(b.targets[1].data[k * m.size() + 9 * 5 + 4], static_cast<float>(m(0, 9 * 5 + 4)));
    EXPECT_EQ(b.joints.data[k * 16 * 72 + 72 + 7], w.joints[72 + 7]);
  }
  EXPECT_THROW(cache.batch({99}), std::invalid_argument);

  // Epoch batches cover every window once, seeded by (seed, epoch).
  const auto batches = cache.epoch_batches(3, 4);
  ASSERT_EQ(batches.size(), 2u);
  EXPECT_EQ(batches[1].size(), 2u);
  std::set<size_t> seen;
  for (const auto& bi : batches) seen.insert(bi.begin(), bi.end());
  EXPECT_EQ(seen.size(), cache.size());
  EXPECT_EQ(cache.epoch_batches(3, 4, true).size(), 1u);
  EXPECT_EQ(batches, cache.epoch_batches(3, 4));
  std::vector<size_t> flat;
  for (const auto& bi : batches) flat.insert(flat.end(), bi.begin(), bi.end());
  EXPECT_EQ(flat, d.epoch_order(3));
}

TEST(WindowCache, EpochBatchesLeaveOutWindowsWithFewFramesWithPoints) {
  const WindowDataset d(dataset_dir(), options());
  const WindowCache cache(d);
  // The frame drops leave the windows with different fractions of frames with points.
  double lowest = 1, highest = 0;
  for (const Window& w : cache.windows()) {
    const double f = visible_fraction(w);
    const auto n = std::count(w.valid.begin(), w.valid.end(), uint8_t{1});
    EXPECT_DOUBLE_EQ(f, static_cast<double>(n) / 16.0);
    lowest = std::min(lowest, f);
    highest = std::max(highest, f);
  }
  ASSERT_LT(lowest, highest);
  std::set<size_t> want;
  for (size_t i = 0; i < cache.size(); ++i)
    if (visible_fraction(cache.windows()[i]) >= highest) want.insert(i);
  EXPECT_EQ(cache.count_visible(highest), want.size());
  EXPECT_EQ(cache.count_visible(0), cache.size());
  // Every kept window exactly once per epoch, none of the others; the order is seeded by the epoch.
  const auto batches = cache.epoch_batches(5, 2, false, highest);
  std::multiset<size_t> seen;
  for (const auto& b : batches) seen.insert(b.begin(), b.end());
  EXPECT_EQ(std::set<size_t>(seen.begin(), seen.end()), want);
  EXPECT_EQ(seen.size(), want.size());
  EXPECT_EQ(batches, cache.epoch_batches(5, 2, false, highest));
  EXPECT_EQ(cache.epoch_batches(5, 4, false, 0), cache.epoch_batches(5, 4));
  // A window without frames with points is never kept (its targets would sit at the sensor).
  Window empty = cache.windows()[0];
  std::fill(empty.valid.begin(), empty.valid.end(), uint8_t{0});
  EXPECT_EQ(visible_fraction(empty), 0.0);
  EXPECT_EQ(visible_fraction(Window{}), 0.0);
}

}  // namespace
}  // namespace bml::capture
