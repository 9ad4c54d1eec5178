#include "bml/capture/window_dataset.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <bml/bodies/frames.hpp>
#include <cmath>
#include <cstring>
#include <set>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/manifest.hpp"
#include "bml/core/npy.hpp"
#include "bml/dataset/pcd_io.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace bml::capture {
namespace {
namespace fs = std::filesystem;

constexpr int kFrames = 40;

// Frame f of sequence s: the subject's centre, walking along x (sensor frame).
Eigen::Vector3d centre(int s, int f) {
  return {5.0 + 0.1 * f, 1.0 + 0.05 * s * f, 0.9};
}

// Frames without points: seq 0 drops frame 5 and has no returns at frame 9 (not dropped).
bool is_dropped(int s, int f) {
  return s == 0 && f == 5;
}
bool is_empty(int s, int f) {
  return is_dropped(s, f) || (s == 0 && f == 9);
}

// A dataset in the generator's format (docs/dataset-format.md): 3 sequences, seq_000002 in val.
// Sensor 1.5 m up yawed by 90 degrees; body frame turned upright (R_wb) at the origin.
const std::vector<double> kWorldFromSensor = {0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 1.5, 0, 0, 0, 1};
const std::vector<double> kWorldFromBody = {0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1};

void write_dataset(const fs::path& dir) {
  Manifest manifest;
  for (int s = 0; s < 3; ++s) {
    const std::string name = "seq_00000" + std::to_string(s);
    fs::create_directories(dir / name / "human");
    std::vector<double> poses, trans, joints, occlusion;
    std::vector<int64_t> dropped;
    Stream rng(3, static_cast<uint64_t>(s), "test/points");
    for (int f = 0; f < kFrames; ++f) {
      const Eigen::Vector3d c = centre(s, f);
      dataset::PointCloud cloud;
      cloud.resize(is_empty(s, f) ? 0 : static_cast<size_t>(300 + 13 * f));
      for (size_t i = 0; i < cloud.size(); ++i) {
        cloud.x[i] = static_cast<float>(c.x() + rng.uniform(-0.2, 0.2));
        cloud.y[i] = static_cast<float>(c.y() + rng.uniform(-0.2, 0.2));
        cloud.z[i] = static_cast<float>(c.z() + rng.uniform(-0.8, 0.8));
        cloud.label[i] = 1;
      }
      char file[32];
      std::snprintf(file, sizeof file, "human/%06d.pcd", f);
      dataset::write_pcd(dir / name / file, cloud);
      manifest.add_file(dir, name + "/" + file);
      for (int k = 0; k < 72; ++k) poses.push_back(0.01 * k + 0.001 * f + s);
      for (int k = 0; k < 24; ++k)
        for (int d = 0; d < 3; ++d) joints.push_back(c[d] + 0.02 * k * (d + 1) + (k == 0 ? 0.05 : 0.0));
      trans.insert(trans.end(), {0.1 * f, 0.9, -0.2 * f});
      occlusion.push_back(0.01 * f);
      dropped.push_back(is_dropped(s, f) ? 1 : 0);
    }
    const size_t t = kFrames;
    std::vector<double> betas(10);
    for (int b = 0; b < 10; ++b) betas[b] = 0.1 * b - s;
    npy::save_npz(dir / name / "motion.npz",
                  {{"poses", npy::Array::from_double({t, 72}, poses)},
                   {"trans", npy::Array::from_double({t, 3}, trans)},
                   {"betas", npy::Array::from_double({10}, betas)},
                   {"joints", npy::Array::from_double({t, 24, 3}, joints)},
                   {"occlusion", npy::Array::from_double({t}, occlusion)},
                   {"dropped", npy::Array::from_int64({t}, dropped)},
                   {"world_from_sensor", npy::Array::from_double({4, 4}, kWorldFromSensor)},
                   {"world_from_body", npy::Array::from_double({4, 4}, kWorldFromBody)}});
    manifest.add_file(dir, name + "/motion.npz");
  }
  manifest.metadata_json =
      R"({"format":"bmlicap-dataset","splits":{"train":["seq_000001","seq_000000"],"val":["seq_000002"]}})";
  manifest.write(dir);
}

WindowOptions options16() {
  WindowOptions o;
  o.frames = 16;
  o.stride = 8;
  o.sampling.points = 64;
  o.levels.frames = 16;
  return o;
}

struct Fixture : ::testing::Test {
  void SetUp() override {
    dir = bml::test::scratch_dir() / "ds";
    write_dataset(dir);
  }
  fs::path dir;
};

using WindowDatasetTest = Fixture;

// Sensor-frame value of element i of (T, ..., 3) data, given its frame t.
float uncentred(const Window& w, const std::vector<float>& v, size_t i, int t) {
  return v[i] + w.offset[static_cast<size_t>(t) * 3 + i % 3];
}

TEST(WindowStarts, StrideAndTail) {
  EXPECT_EQ(window_starts(40, 16, 8, false), (std::vector<int>{0, 8, 16, 24}));
  EXPECT_EQ(window_starts(40, 16, 16, false), (std::vector<int>{0, 16}));
  EXPECT_EQ(window_starts(40, 16, 16, true), (std::vector<int>{0, 16, 32}));
  EXPECT_EQ(window_starts(32, 16, 16, true), (std::vector<int>{0, 16}));
  EXPECT_EQ(window_starts(10, 16, 16, false), (std::vector<int>{}));
  EXPECT_EQ(window_starts(10, 16, 16, true), (std::vector<int>{0}));
}

TEST_F(WindowDatasetTest, SplitsAndWindowCounts) {
  const WindowDataset train(dir, options16(), Split::kTrain);
  EXPECT_EQ(train.sequences(), (std::vector<std::string>{"seq_000000", "seq_000001"}));
  EXPECT_EQ(train.sequence_frames(), (std::vector<int>{kFrames, kFrames}));
  ASSERT_EQ(train.size(), 8u);
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(train.windows()[i].sequence, static_cast<int>(i / 4));
    EXPECT_EQ(train.windows()[i].start, static_cast<int>(8 * (i % 4)));
  }
  EXPECT_EQ(WindowDataset(dir, options16(), Split::kVal).sequences(),
            (std::vector<std::string>{"seq_000002"}));
  EXPECT_EQ(WindowDataset(dir, options16(), Split::kAll).size(), 12u);

  const Window w = train.load(5);
  EXPECT_EQ(w.sequence, "seq_000001");
  EXPECT_EQ(w.start, 8);
  EXPECT_EQ(w.points.size(), 16u * 64 * 3);
  EXPECT_EQ(w.joints.size(), 16u * 24 * 3);
  for (int t = 0; t < 16; ++t) EXPECT_EQ(w.frame_index[t], 8 + t);
  // T = 32 windows with the default schedule {4, 2, 1}.
  WindowOptions o32 = options16();
  o32.frames = o32.levels.frames = 32;
  const WindowDataset d32(dir, o32);
  EXPECT_EQ(d32.size(), 4u);  // starts 0 and 8 of 40 frames
  const Window w32 = d32.load(0);
  ASSERT_EQ(w32.targets.size(), 3u);
  EXPECT_EQ(w32.targets[0].rows(), 8);
  EXPECT_EQ(w32.targets[2].rows(), 32);
}

TEST_F(WindowDatasetTest, GroundTruthIsCopiedWithFramesKept) {
  const WindowDataset d(dir, options16());
  const Window w = d.load(1);  // seq_000000 frames 8..23
  const auto motion = npy::load_npz(dir / "seq_000000" / "motion.npz");
  const auto poses = motion.at("poses").as_double(), joints = motion.at("joints").as_double();
  for (int t = 0; t < 16; ++t) {
    const size_t f = static_cast<size_t>(8 + t);
    // The root turns with sensor_from_body (a -90 degree yaw, seen in the body frame about +Y).
    const Eigen::Vector3d aa(poses[f * 72], poses[f * 72 + 1], poses[f * 72 + 2]);
    const Eigen::Matrix3d r = Eigen::AngleAxisd(aa.norm(), aa.normalized()).toRotationMatrix();
    const Eigen::Matrix3d sb = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                               bodies::body_to_world_rotation();
    const Eigen::Vector3d wa(w.poses[t * 72], w.poses[t * 72 + 1], w.poses[t * 72 + 2]);
    const Eigen::Matrix3d got = Eigen::AngleAxisd(wa.norm(), wa.normalized()).toRotationMatrix();
    EXPECT_LT((got - bodies::root_to_sensor_aligned(sb, r)).norm(), 1e-5);
    EXPECT_LT((bodies::root_from_sensor_aligned(sb, got) - r).norm(), 1e-5);
    for (size_t k = 0; k < 72; ++k) {
      if (k >= 3) {
        EXPECT_EQ(w.poses[t * 72 + k], static_cast<float>(poses[f * 72 + k]));
      }
      EXPECT_NEAR(uncentred(w, w.joints, t * 72 + k, t), joints[f * 72 + k], 1e-5);
    }
    EXPECT_FLOAT_EQ(w.occlusion[t], 0.01f * static_cast<float>(f));
  }
  ASSERT_EQ(w.betas.size(), 10u);
  EXPECT_FLOAT_EQ(w.betas[3], 0.3f);
}

TEST_F(WindowDatasetTest, DroppedAndEmptyFramesArePlaceholders) {
  WindowOptions o = options16();
  const Window zeros = WindowDataset(dir, o).load(0);  // seq_000000 frames 0..15
  for (int t = 0; t < 16; ++t) {
    EXPECT_EQ(zeros.dropped[t], t == 5) << t;
    EXPECT_EQ(zeros.valid[t], !(t == 5 || t == 9)) << t;
    EXPECT_EQ(zeros.raw_points[t], is_empty(0, t) ? 0 : 300 + 13 * t);
  }
  for (int t : {5, 9})
    for (int i = 0; i < 64 * 3; ++i) ASSERT_EQ(zeros.points[static_cast<size_t>(t) * 64 * 3 + i], 0.0f);

  o.drop_fill = DropFill::kRepeatPrevious;
  const Window rep = WindowDataset(dir, o).load(0);
  // The placeholder holds the previous frame's points in place (sensor frame).
  for (int t : {5, 9})
    for (size_t i = 0; i < 64 * 3; ++i) {
      const size_t at = static_cast<size_t>(t) * 64 * 3 + i, prev = at - 64 * 3;
      ASSERT_NEAR(uncentred(rep, rep.points, at, t), uncentred(rep, rep.points, prev, t - 1), 1e-5);
    }
  // Real frames are the same whatever the fill.
  for (size_t i = 0; i < 4 * 64 * 3; ++i) ASSERT_EQ(rep.points[i], zeros.points[i]);
}

TEST_F(WindowDatasetTest, CentringAndUncentring) {
  WindowOptions o = options16();
  o.centroid_sigma = 0;  // per-frame means
  const WindowDataset d(dir, o);
  const Window w = d.load(4);  // seq_000001 frames 0..15
  for (int t = 0; t < 16; ++t) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i = 0; i < 64; ++i)
      for (int c = 0; c < 3; ++c) mean[c] += w.points[(static_cast<size_t>(t) * 64 + i) * 3 + c] / 64.0;
    EXPECT_LT(mean.norm(), 0.15) << t;
    // The offset is the frame's point mean, near the subject's centre.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(w.offset[t * 3 + c], centre(1, t)[c], 0.12);
    // Un-centring restores the sampled sensor-frame points.
    char file[32];
    std::snprintf(file, sizeof file, "%06d.pcd", t);
    const dataset::PointCloud raw = dataset::read_pcd(dir / "seq_000001" / "human" / file);
    Points p(static_cast<long>(raw.size()), 3);
    for (size_t i = 0; i < raw.size(); ++i) p.row(static_cast<long>(i)) << raw.x[i], raw.y[i], raw.z[i];
    Stream unused(0, 0, "unused");
    const SampledPoints s = sample_points(p, o.sampling, unused);
    for (int i = 0; i < 64; ++i)
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(uncentred(w, w.points, (static_cast<size_t>(t) * 64 + i) * 3 + c, t), s.points(i, c),
                    2e-6);
  }

  // Smoothed (default): the window of centred points still averages to about 0, and the offsets
  // follow the walk smoothly, filling the placeholder frames.
  o.centroid_sigma = 2.0;
  const Window sm = WindowDataset(dir, o).load(0);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  for (int t = 0; t < 16; ++t) {
    if (!sm.valid[t]) continue;
    for (int i = 0; i < 64 * 3; ++i) mean[i % 3] += sm.points[static_cast<size_t>(t) * 64 * 3 + i];
    n += 64;
  }
  EXPECT_LT((mean / n).norm(), 0.1);
  EXPECT_NEAR(sm.offset[5 * 3], centre(0, 5).x(), 0.05);
  EXPECT_NEAR(sm.offset[9 * 3], centre(0, 9).x(), 0.05);

  // GT pelvis centring: joint 0 sits at the origin of every frame.
  o.centering = Centering::kGtPelvis;
  const Window gt = WindowDataset(dir, o).load(0);
  for (int t = 0; t < 16; ++t)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(gt.joints[static_cast<size_t>(t) * 72 + c], 0.0, 1e-6);

  o.centering = Centering::kNone;
  const Window none = WindowDataset(dir, o).load(0);
  for (float v : none.offset) EXPECT_EQ(v, 0.0f);
}

TEST(SmoothCentroids, InterpolatesGapsAndSmooths) {
  Eigen::MatrixXd c(5, 3);
  c << 0, 0, 0, 9, 9, 9, 2, 0, 0, 3, 0, 0, 9, 9, 9;
  const std::vector<uint8_t> has = {1, 0, 1, 1, 0};
  const Eigen::MatrixXd filled = smooth_centroids(c, has, 0);
  EXPECT_DOUBLE_EQ(filled(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(filled(4, 0), 3.0);
  const Eigen::MatrixXd flat = smooth_centroids(c, has, std::numeric_limits<double>::infinity());
  for (int t = 0; t < 5; ++t) EXPECT_DOUBLE_EQ(flat(t, 0), (0 + 1 + 2 + 3 + 3) / 5.0);
  // A linear walk stays linear inside the window under symmetric smoothing.
  Eigen::MatrixXd line(9, 3);
  for (int t = 0; t < 9; ++t) line.row(t) << t, 2 * t, 1;
  const Eigen::MatrixXd s = smooth_centroids(line, std::vector<uint8_t>(9, 1), 1.0);
  EXPECT_NEAR(s(4, 0), 4.0, 1e-12);
  EXPECT_NEAR(s(4, 1), 8.0, 1e-12);
  EXPECT_GT(s(0, 0), 0.0);  // pulled inwards at the edge
  EXPECT_EQ(smooth_centroids(line, std::vector<uint8_t>(9, 0), 1.0).cwiseAbs().maxCoeff(), 0.0);
}

TEST_F(WindowDatasetTest, TargetsEqualLevelBuilderOnCentredJoints) {
  const WindowDataset d(dir, options16());
  const Window w = d.load(2);
  const auto joints = npy::load_npz(dir / "seq_000000" / "motion.npz").at("joints").as_double();
  Trajectory j(16, 72);
  for (int t = 0; t < 16; ++t)
    for (int k = 0; k < 72; ++k)
      j(t, k) = joints[static_cast<size_t>(w.frame_index[t]) * 72 + k] - double{w.offset[t * 3 + k % 3]};
  const std::vector<Trajectory> expect = LevelBuilder(d.options().levels).targets(j);
  ASSERT_EQ(w.targets.size(), expect.size());
  for (size_t l = 0; l < expect.size(); ++l) EXPECT_EQ(w.targets[l], expect[l]) << l;
  EXPECT_EQ(w.targets[0].rows(), 4);
  EXPECT_EQ(w.targets[1].rows(), 8);
  EXPECT_EQ(w.targets[2].cols(), 24 * 9);
}

// canonical_azimuth: each frame turned by -view_yaw(offset) about Z; uncentre_frame undoes it.
TEST_F(WindowDatasetTest, CanonicalAzimuthTurnsEachFrameOntoX) {
  WindowOptions o = options16();
  const Window plain = WindowDataset(dir, o).load(4);
  o.canonical_azimuth = true;
  const WindowDataset d(dir, o);
  const Window w = d.load(4);
  EXPECT_TRUE(w.canonical_azimuth);
  EXPECT_FALSE(plain.canonical_azimuth);
  EXPECT_EQ(w.offset, plain.offset);
  const auto at = [](const std::vector<float>& v, size_t i) {
    return Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  };
  double largest_yaw = 0;
  for (int t = 0; t < 16; ++t) {
    const double yaw = view_yaw(&w.offset[static_cast<size_t>(t) * 3]);
    EXPECT_NEAR(yaw, std::atan2(double{w.offset[t * 3 + 1]}, double{w.offset[t * 3]}), 1e-12);
    largest_yaw = std::max(largest_yaw, std::abs(yaw));
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    // The offset itself would lie on +X.
    const Eigen::Vector3d c = turn * at(w.offset, static_cast<size_t>(t));
    EXPECT_NEAR(c.y(), 0.0, 1e-6);
    EXPECT_GT(c.x(), 0.0);
    for (size_t i = 0; i < 64; i += 7) {
      const size_t k = static_cast<size_t>(t) * 64 + i;
      EXPECT_LT((at(w.points, k) - turn * at(plain.points, k)).norm(), 1e-5);
    }
    // Back in the sensor frame: joints and root as the plain window holds them.
    std::vector<float> sensor(72), plain_sensor(72);
    Eigen::Matrix3d root = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const Eigen::Matrix3d plain_root = Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()).toRotationMatrix();
    Eigen::Matrix3d unchanged = plain_root;
    uncentre_frame(w, t, &w.joints[static_cast<size_t>(t) * 72], sensor.data(), root);
    uncentre_frame(plain, t, &plain.joints[static_cast<size_t>(t) * 72], plain_sensor.data(), unchanged);
    EXPECT_TRUE(unchanged.isApprox(plain_root, 1e-12));
    for (int k = 0; k < 72; ++k) {
      EXPECT_NEAR(sensor[k], plain_sensor[k], 1e-5) << t << " " << k;
      EXPECT_NEAR(plain_sensor[k], uncentred(plain, plain.joints, static_cast<size_t>(t) * 72 + k, t), 1e-6);
    }
    const Eigen::Vector3d aa(w.poses[t * 72], w.poses[t * 72 + 1], w.poses[t * 72 + 2]),
        pa(plain.poses[t * 72], plain.poses[t * 72 + 1], plain.poses[t * 72 + 2]);
    const Eigen::Matrix3d r = Eigen::AngleAxisd(aa.norm(), aa.normalized()).toRotationMatrix();
    const Eigen::Matrix3d pr = Eigen::AngleAxisd(pa.norm(), pa.normalized()).toRotationMatrix();
    EXPECT_LT((view_root_turn(yaw) * r - pr).norm(), 1e-5) << t;
    for (int k = 3; k < 72; ++k) EXPECT_EQ(w.poses[t * 72 + k], plain.poses[t * 72 + k]);
  }
  EXPECT_GT(largest_yaw, 0.1);
  // The targets are those of the turned joints.
  Trajectory j(16, 72);
  for (int t = 0; t < 16; ++t)
    for (int k = 0; k < 72; ++k) j(t, k) = w.joints[static_cast<size_t>(t) * 72 + k];
  const std::vector<Trajectory> expect = LevelBuilder(d.options().levels).targets(j);
  for (size_t l = 0; l < expect.size(); ++l)
    EXPECT_LT((w.targets[l] - expect[l]).cwiseAbs().maxCoeff(), 1e-5) << l;
  EXPECT_EQ(view_yaw(std::vector<float>{0, 0, 1}.data()), 0.0);
}

TEST_F(WindowDatasetTest, SameBytesWhateverTheThreadCount) {
  WindowOptions o = options16();
  o.sampling.method = SamplingMethod::kRandom;
  o.seed = 77;
  const WindowDataset d(dir, o);
  std::vector<Window> one, two;
  tbb::task_arena(1).execute([&] { one = d.load_sequence(0); });
  tbb::task_arena(2).execute([&] { two = d.load_sequence(0); });
  ASSERT_EQ(one.size(), 4u);
  ASSERT_EQ(two.size(), 4u);
  for (size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one[i].points.size(), two[i].points.size());
    EXPECT_EQ(std::memcmp(one[i].points.data(), two[i].points.data(), one[i].points.size() * sizeof(float)),
              0);
    EXPECT_EQ(one[i].offset, two[i].offset);
    EXPECT_EQ(one[i].targets[2], two[i].targets[2]);
  }
  // The single-window path gives the same window; another seed other points.
  EXPECT_EQ(d.load(1).points, one[1].points);
  o.seed = 78;
  EXPECT_NE(WindowDataset(dir, o).load(1).points, one[1].points);
}

TEST_F(WindowDatasetTest, PaddedTailRepeatsTheLastFrame) {
  WindowOptions o = options16();
  o.stride = 16;
  o.pad_tail = true;
  const WindowDataset d(dir, o);
  ASSERT_EQ(d.size(), 6u);
  const Window w = d.load(2);
  EXPECT_EQ(w.start, 32);
  for (int t = 0; t < 16; ++t) {
    EXPECT_EQ(w.padded[t], t >= 8);
    EXPECT_EQ(w.frame_index[t], std::min(32 + t, kFrames - 1));
  }
  for (int t = 8; t < 16; ++t)
    for (size_t i = 0; i < 64 * 3; ++i) {
      ASSERT_NEAR(uncentred(w, w.points, t * 64 * 3 + i, t), uncentred(w, w.points, 7 * 64 * 3 + i, 7), 1e-5);
      ASSERT_NEAR(uncentred(w, w.joints, t * 72 + i % 72, t), uncentred(w, w.joints, 7 * 72 + i % 72, 7),
                  1e-5);
    }
}

TEST_F(WindowDatasetTest, EpochOrderIsASeededPermutation) {
  const WindowDataset d(dir, options16(), Split::kAll);
  const std::vector<size_t> a = d.epoch_order(0), b = d.epoch_order(0), c = d.epoch_order(1);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(std::set<size_t>(a.begin(), a.end()).size(), d.size());
  EXPECT_EQ(*std::max_element(a.begin(), a.end()), d.size() - 1);
  EXPECT_NE(epoch_order(12, 1, 0), epoch_order(12, 2, 0));
}

// Runs `make` and returns the InputError message (empty when nothing was thrown).
template <class F>
std::string input_error(F make) {
  try {
    make();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST_F(WindowDatasetTest, BadDirectoriesAndOptionsAreInputErrors) {
  const fs::path missing = dir.parent_path() / "nowhere";
  EXPECT_NE(input_error([&] {
              WindowDataset{missing, options16()};
            }).find(missing.string()),
            std::string::npos);

  const fs::path bare = dir.parent_path() / "bare";
  fs::create_directories(bare);
  const std::string no_manifest = input_error([&] { WindowDataset{bare, options16()}; });
  EXPECT_NE(no_manifest.find(bare.string()), std::string::npos);
  EXPECT_NE(no_manifest.find("manifest.json"), std::string::npos);

  Manifest m;
  m.metadata_json = R"({"format":"other"})";
  m.write(bare);
  const std::string no_splits = input_error([&] { WindowDataset{bare, options16()}; });
  EXPECT_NE(no_splits.find((bare / "manifest.json").string()), std::string::npos);
  EXPECT_NE(no_splits.find("splits"), std::string::npos);

  WindowOptions o = options16();
  o.levels.frames = 32;
  EXPECT_NE(input_error([&] { WindowDataset{dir, o}; }).find("levels.frames"), std::string::npos);

  // A frame file gone missing is named when the window is read.
  fs::remove(dir / "seq_000001" / "human" / "000003.pcd");
  const WindowDataset d(dir, options16());
  EXPECT_NE(input_error([&] { d.load(4); }).find("000003.pcd"), std::string::npos);
  // motion.npz with the wrong number of frames.
  npy::Archive bad = npy::load_npz(dir / "seq_000000" / "motion.npz");
  bad["joints"] = npy::Array::from_double({3, 24, 3}, std::vector<double>(3 * 72, 0.0));
  npy::save_npz(dir / "seq_000000" / "motion.npz", bad);
  const std::string frames = input_error([&] { d.load(0); });
  EXPECT_NE(frames.find("motion.npz"), std::string::npos);
  EXPECT_NE(frames.find("joints"), std::string::npos);
}

}  // namespace
}  // namespace bml::capture
