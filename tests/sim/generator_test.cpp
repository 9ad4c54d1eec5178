#include "bml/sim/generator.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <thread>

#include <fmt/format.h>

#include "bml/bodies/body_model.hpp"
#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/manifest.hpp"
#include "bml/core/npy.hpp"
#include "bml/dataset/pcd_io.hpp"
#include "bml/scenes/layout.hpp"
#include "bml/testsupport/generated_dataset.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace fs = std::filesystem;

namespace {

bml::sim::GeneratorConfig small_config() {
  bml::sim::GeneratorConfig c = bml::test::small_scenario(99, 3, 4, "vlp-16");
  c.output.frame_pcd = true;
  c.scene.clutter.count = 4;
  c.scene.subject.actions = {"walk"};
  return c;
}

bml::sim::GenerateOptions options(const fs::path& out, int workers = 1) {
  bml::sim::GenerateOptions o;
  o.out = out;
  o.workers = workers;
  o.resolved_config_yaml = "dataset: {}\n";
  return o;
}

std::vector<bml::ManifestEntry> entries(const fs::path& dir) {
  return bml::Manifest::read(dir).files;
}

void expect_same(const fs::path& a, const fs::path& b) {
  const auto ea = entries(a), eb = entries(b);
  ASSERT_EQ(ea.size(), eb.size());
  for (size_t i = 0; i < ea.size(); ++i) {
    EXPECT_EQ(ea[i].path, eb[i].path);
    EXPECT_EQ(ea[i].sha256, eb[i].sha256) << ea[i].path;
  }
}

TEST(Generator, WritesPairedDataWithLabels) {
  const auto dir = bml::test::scratch_dir();
  const auto s = bml::sim::generate(small_config(), options(dir / "a"));
  EXPECT_TRUE(s.complete);
  EXPECT_EQ(s.generated, 3);
  const fs::path seq = dir / "a" / "seq_000000";
  const auto motion = bml::npy::load_npz(seq / "motion.npz");
  EXPECT_EQ(motion.at("poses").shape, (std::vector<size_t>{4, 72}));
  EXPECT_EQ(motion.at("joints").shape, (std::vector<size_t>{4, 24, 3}));
  EXPECT_EQ(motion.at("occlusion").shape, (std::vector<size_t>{4}));
  const auto human = bml::dataset::read_pcd(seq / "human" / "000000.pcd");
  const auto frame = bml::dataset::read_pcd(seq / "frames" / "000000.pcd");
  EXPECT_GT(human.size(), 20u);
  EXPECT_GT(frame.size(), human.size());
  // Human points sit near the subject's joints (sensor frame).
  const auto joints = motion.at("joints").as_double();
  double cx = 0, cy = 0;
  for (size_t i = 0; i < human.size(); ++i) {
    cx += human.x[i] / human.size();
    cy += human.y[i] / human.size();
  }
  EXPECT_NEAR(cx, joints[0], 0.5);
  EXPECT_NEAR(cy, joints[1], 0.5);
  for (auto p : human.part) EXPECT_GE(p, 0);
  EXPECT_TRUE(bml::verify_manifest(dir / "a").ok());
}

// Per-part materials: bright legs, dark everything else; intensity follows (noise off).
TEST(Generator, PartReflectivityShowsInTheIntensity) {
  const auto dir = bml::test::scratch_dir();
  auto c = small_config();
  c.sensor.noise.enabled = false;
  c.dataset.sequences = 1;
  c.scene.subject.part_reflectivity.assign(24, 0.1);
  for (int leg : {1, 2, 4, 5}) c.scene.subject.part_reflectivity[leg] = 0.9;  // hips and knees
  bml::sim::generate(c, options(dir / "a"));
  double legs = 0, rest = 0;
  int n_legs = 0, n_rest = 0;
  for (int f = 0; f < 4; ++f) {
    const auto human = bml::dataset::read_pcd(dir / "a" / "seq_000000" / "human" / ("00000" + std::to_string(f) + ".pcd"));
    for (size_t i = 0; i < human.size(); ++i) {
      const int p = human.part[i];
      const bool leg = p == 1 || p == 2 || p == 4 || p == 5;
      (leg ? legs : rest) += human.intensity[i];
      ++(leg ? n_legs : n_rest);
    }
  }
  ASSERT_GT(n_legs, 10);
  ASSERT_GT(n_rest, 10);
  EXPECT_GT(legs / n_legs, 3.0 * rest / n_rest);

  // Jitter moves each part within its range, per sequence.
  bml::scenes::SceneSpec scene;
  scene.subject.reflectivity_jitter = 0.2;
  const auto l = bml::scenes::sample_layout(scene, c.sensor, 3, 0);
  ASSERT_EQ(l.part_reflectivity.size(), 24u);
  for (double r : l.part_reflectivity) EXPECT_NEAR(r, scene.subject.reflectivity, 0.2);
  EXPECT_NE(l.part_reflectivity[0], l.part_reflectivity[1]);
  scene.subject.part_reflectivity = {0.5, 0.5};
  EXPECT_THROW(bml::scenes::validate(scene), bml::InputError);
}

TEST(Generator, SameBytesWhateverTheWorkersShardsOrInterruption) {
  const auto dir = bml::test::scratch_dir();
  const auto c = small_config();
  bml::sim::generate(c, options(dir / "one", 1));
  bml::sim::generate(c, options(dir / "two", 2));
  expect_same(dir / "one", dir / "two");

  // The union of shards equals the unsharded run.
  for (int k = 0; k < 2; ++k) {
    auto o = options(dir / "shards");
    o.shard_index = k;
    o.shard_count = 2;
    const auto s = bml::sim::generate(c, o);
    EXPECT_EQ(s.complete, k == 1);
  }
  expect_same(dir / "one", dir / "shards");

  // A sequence left unfinished (no sequence.json) is redone by --resume.
  fs::copy(dir / "one", dir / "resumed", fs::copy_options::recursive);
  fs::remove(dir / "resumed" / "seq_000001" / "sequence.json");
  fs::remove(dir / "resumed" / "seq_000001" / "motion.npz");
  fs::remove(dir / "resumed" / "manifest.json");
  auto o = options(dir / "resumed");
  o.resume = true;
  const auto s = bml::sim::generate(c, o);
  EXPECT_EQ(s.generated, 1);
  EXPECT_EQ(s.skipped, 2);
  expect_same(dir / "one", dir / "resumed");
}

TEST(Generator, KilledRunResumesToTheSameBytes) {
  const auto dir = bml::test::scratch_dir();
  auto c = small_config();
  c.dataset.sequences = 4;
  bml::sim::generate(c, options(dir / "reference"));

  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    bml::sim::generate(c, options(dir / "killed"));
    _exit(0);
  }
  // SIGKILL as soon as the first sequence is done.
  for (int i = 0; i < 6000 && !fs::exists(dir / "killed" / "seq_000000" / "sequence.json"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_FALSE(fs::exists(dir / "killed" / "manifest.json"));
  auto o = options(dir / "killed");
  o.resume = true;
  EXPECT_TRUE(bml::sim::generate(c, o).complete);
  expect_same(dir / "reference", dir / "killed");
}

TEST(Generator, BadConfigIsRefusedBeforeAnythingIsWritten) {
  const auto dir = bml::test::scratch_dir();
  auto c = small_config();
  c.sensor.model = "no-such-lidar";
  EXPECT_THROW(bml::sim::generate(c, options(dir / "x")), bml::InputError);
  EXPECT_FALSE(fs::exists(dir / "x"));
  c = small_config();
  c.scene.subject.actions = {"moonwalk"};
  EXPECT_THROW(bml::sim::generate(c, options(dir / "y")), bml::InputError);
  EXPECT_FALSE(fs::exists(dir / "y"));
}

TEST(Generator, DroppedFramesStayFlaggedAndEmpty) {
  const auto dir = bml::test::scratch_dir();
  auto c = small_config();
  c.dataset.sequences = 1;
  c.dataset.frames = 12;
  c.scene.frame_drops.probability = 0.5;
  c.scene.frame_drops.mean_burst = 2;
  bml::sim::generate(c, options(dir / "d"));
  const auto motion = bml::npy::load_npz(dir / "d" / "seq_000000" / "motion.npz");
  const auto dropped = motion.at("dropped").as_int64();
  const auto points = motion.at("points").as_int64();
  int n = 0;
  for (size_t f = 0; f < dropped.size(); ++f) {
    n += static_cast<int>(dropped[f]);
    if (dropped[f])
      EXPECT_EQ(points[f], 0);
    else
      EXPECT_GT(points[f], 0);
  }
  EXPECT_GT(n, 0);
  EXPECT_LT(n, 12);
}

// On a hillside with bumps the scan's ground returns lie on the terrain, and the subject walks
// on it: lifted by the ground under its root, its lowest foot joint stays within a few
// centimetres of the ground under it (an uphill foot sinks by about half a stride times the
// gradient: the kinematic subject does not bend its legs to the slope).
TEST(Generator, ScanAndSubjectStandOnUnevenGround) {
  const auto dir = bml::test::scratch_dir();
  auto c = small_config();
  c.dataset.sequences = 1;
  c.dataset.frames = 6;
  c.sensor.model = "os1-64";
  c.sensor.noise.enabled = false;
  c.scene.ground.kind = "heightfield";
  c.scene.ground.slope_deg = 8;
  c.scene.ground.slope_azimuth_deg = 40;
  c.scene.ground.amplitude_m = 0.4;
  c.scene.ground.wavelength_m = 6;
  c.scene.ground.extent_m = 50;
  c.scene.subject.min_distance_m = c.scene.subject.max_distance_m = 7;
  ASSERT_TRUE(bml::sim::generate(c, options(dir / "h")).complete);
  const auto layout = bml::scenes::sample_layout(c.scene, c.sensor, c.dataset.seed, 0);
  ASSERT_FALSE(layout.terrain.flat());
  const fs::path seq = dir / "h" / "seq_000000";
  const auto motion = bml::npy::load_npz(seq / "motion.npz");
  const auto m = motion.at("world_from_sensor").as_double();
  Eigen::Matrix4d world_from_sensor;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) world_from_sensor(r, k) = m[static_cast<size_t>(4 * r + k)];
  const auto frame = bml::dataset::read_pcd(seq / "frames" / "000000.pcd");
  int ground = 0;
  double worst = 0, spread_lo = INFINITY, spread_hi = -INFINITY;
  for (size_t i = 0; i < frame.size(); ++i) {
    if (frame.label[i] != static_cast<uint8_t>(bml::dataset::Label::kGround)) continue;
    const Eigen::Vector4d p = world_from_sensor * Eigen::Vector4d(frame.x[i], frame.y[i], frame.z[i], 1);
    const double h = layout.terrain.height(p.x(), p.y());
    worst = std::max(worst, std::abs(p.z() - h));
    spread_lo = std::min(spread_lo, h), spread_hi = std::max(spread_hi, h);
    ++ground;
  }
  EXPECT_GT(ground, 5000);
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(spread_hi - spread_lo, 1.0);  // the scan saw the ground rise and fall
  const auto joints = motion.at("joints_world").as_double();
  for (size_t f = 0; f < 6; ++f) {
    double clearance = INFINITY;
    for (size_t k : {7, 8, 10, 11}) {  // ankles and feet
      const double* p = &joints[(f * 24 + k) * 3];
      clearance = std::min(clearance, p[2] - layout.terrain.height(p[0], p[1]));
    }
    EXPECT_GT(clearance, -0.06) << "frame " << f;
    EXPECT_LT(clearance, 0.2) << "frame " << f;
  }
}

// crop.method: segmented writes the label-free segmenter's crop to human/ and scores it per frame
// against the labels; the labels' crop stays the default.
TEST(Generator, SegmentedCropIsWrittenAndScoredAgainstTheLabels) {
  const auto dir = bml::test::scratch_dir();
  auto c = small_config();
  c.dataset.sequences = 1;
  c.dataset.frames = 8;
  c.sensor.model = "os1-64";
  c.sensor.columns = 1024;
  c.scene.clutter.count = 20;
  c.scene.subject.min_distance_m = 6;
  c.scene.subject.max_distance_m = 10;
  c.crop.method = "segmented";
  ASSERT_TRUE(bml::sim::generate(c, options(dir / "s")).complete);
  const fs::path seq = dir / "s" / "seq_000000";
  const auto motion = bml::npy::load_npz(seq / "motion.npz");
  const auto precision = motion.at("crop_precision").as_double(bml::npy::Finite::kAllow);
  const auto recall = motion.at("crop_recall").as_double(bml::npy::Finite::kAllow);
  const auto counts = motion.at("human_points").as_int64();
  ASSERT_EQ(precision.size(), 8u);
  double p = 0, r = 0;
  for (size_t f = 0; f < 8; ++f) {
    p += precision[f] / 8, r += recall[f] / 8;
    const auto human = bml::dataset::read_pcd(seq / "human" / fmt::format("{:06d}.pcd", f));
    EXPECT_EQ(static_cast<int64_t>(human.size()), counts[f]);
  }
  EXPECT_GT(p, 0.95);
  EXPECT_GT(r, 0.9);
  EXPECT_NE(bml::read_file(seq / "sequence.json").find("\"crop\": \"segmented\""), std::string::npos);
  // The default crop has no scores.
  c.crop.method = "labels";
  ASSERT_TRUE(bml::sim::generate(c, options(dir / "l")).complete);
  EXPECT_FALSE(bml::npy::load_npz(dir / "l" / "seq_000000" / "motion.npz").count("crop_precision"));
}

}  // namespace

namespace {

// Pedestrians appear in the scans with their own class and instances, stay out of the subject's
// crop, and their joints are written beside the subject's.
TEST(Generator, PedestriansAreScannedLabelledAndRecorded) {
  const auto dir = bml::test::scratch_dir();
  auto c = small_config();
  c.dataset.sequences = 1;
  c.sensor.model = "os1-64";
  c.scene.clutter.count = 0;
  c.scene.pedestrians.count = 3;
  c.scene.pedestrians.min_radius_m = 3;
  c.scene.pedestrians.max_radius_m = 8;
  ASSERT_TRUE(bml::sim::generate(c, options(dir / "p")).complete);
  const fs::path seq = dir / "p" / "seq_000000";
  const auto motion = bml::npy::load_npz(seq / "motion.npz");
  ASSERT_EQ(motion.at("pedestrian_joints_world").shape, (std::vector<size_t>{4, 3, 24, 3}));
  const auto walkers = motion.at("pedestrian_joints_world").as_double();
  std::set<int32_t> instances;
  size_t walker_points = 0;
  for (int f = 0; f < 4; ++f) {
    const auto frame = bml::dataset::read_pcd(seq / "frames" / fmt::format("{:06d}.pcd", f));
    for (size_t i = 0; i < frame.size(); ++i) {
      if (frame.label[i] != static_cast<uint8_t>(bml::dataset::Label::kPedestrian)) continue;
      ++walker_points;
      instances.insert(frame.instance[i]);
      EXPECT_EQ(frame.part[i], -1);
    }
    const auto human = bml::dataset::read_pcd(seq / "human" / fmt::format("{:06d}.pcd", f));
    for (auto l : human.label) EXPECT_EQ(l, static_cast<uint8_t>(bml::dataset::Label::kHuman));
  }
  EXPECT_GT(walker_points, 500u);
  EXPECT_GE(instances.size(), 2u);
  EXPECT_EQ(instances.count(0), 0u);
  // Each pedestrian's pelvis is where the layout started it, and moves between frames.
  const auto layout = bml::scenes::sample_layout(c.scene, c.sensor, c.dataset.seed, 0);
  for (size_t k = 0; k < 3; ++k) {
    const Eigen::Vector2d start = layout.pedestrians[k].world_from_body.translation().head<2>();
    const double* p0 = &walkers[(0 * 3 + k) * 72];
    const double* p3 = &walkers[(3 * 3 + k) * 72];
    EXPECT_LT((Eigen::Vector2d(p0[0], p0[1]) - start).norm(), 0.5);
    EXPECT_GT(std::hypot(p3[0] - p0[0], p3[1] - p0[1]), 0.1);
  }
  EXPECT_NE(bml::read_file(seq / "sequence.json").find("\"pedestrians\": 3"), std::string::npos);
}

}  // namespace

namespace {

Eigen::Matrix4d matrix(const bml::npy::Archive& npz, const std::string& key) {
  const auto v = npz.at(key).as_double();
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) m(r, k) = v[static_cast<size_t>(4 * r + k)];
  return m;
}

// A second sensor on a post behind the subject scans the same interval: its points, taken to the
// world through its own mount, land on the ground plane and on the subject's joints; it sees the
// subject's far side; drops are shared; a rig at another frame rate is refused.
TEST(Generator, RigSensorsScanTheSameSceneFromTheirOwnMounts) {
  const auto dir = bml::test::scratch_dir();
  auto c = small_config();
  c.dataset.sequences = 1;
  c.sensor.noise.enabled = false;
  c.scene.frame_drops.probability = 0.3;
  c.scene.subject.min_distance_m = c.scene.subject.max_distance_m = 5;
  bml::scenes::RigSensorSpec post;
  post.name = "post";
  post.mount = "world";
  post.sensor.model = "os1-64";
  post.sensor.columns = 512;
  post.sensor.noise.enabled = false;
  c.rig = {post};
  // The post stands 5 m beyond the subject's start, on the far side from the primary sensor.
  const auto layout = bml::scenes::sample_layout(c.scene, c.sensor, c.dataset.seed, 0);
  const Eigen::Vector3d far = layout.world_from_body.translation() * 2.0;
  c.rig[0].sensor.position_m = {far.x(), far.y(), 1.2};
  ASSERT_TRUE(bml::sim::generate(c, options(dir / "r")).complete);

  const fs::path seq = dir / "r" / "seq_000000";
  const auto motion = bml::npy::load_npz(seq / "motion.npz");
  const Eigen::Matrix4d world_from_post = matrix(motion, "rig_post_world_from_sensor");
  EXPECT_NEAR(world_from_post(0, 3), far.x(), 1e-9);
  EXPECT_NEAR(world_from_post(2, 3), 1.2, 1e-9);
  ASSERT_EQ(motion.at("rig_post_occlusion").shape, (std::vector<size_t>{4}));
  const auto dropped = motion.at("dropped").as_int64();
  const auto points = motion.at("rig_post_points").as_int64();
  const auto joints = motion.at("joints_world").as_double();
  int scanned = 0;
  for (size_t f = 0; f < 4; ++f) {
    const auto frame = bml::dataset::read_pcd(seq / "sensors" / "post" / "frames" / fmt::format("{:06d}.pcd", f));
    EXPECT_EQ(static_cast<int64_t>(frame.size()), points[f]);
    if (dropped[f]) {
      EXPECT_EQ(frame.size(), 0u);
      continue;
    }
    ++scanned;
    double ground_worst = 0, human_worst = 0;
    size_t human = 0;
    for (size_t i = 0; i < frame.size(); ++i) {
      const Eigen::Vector4d p = world_from_post * Eigen::Vector4d(frame.x[i], frame.y[i], frame.z[i], 1);
      if (frame.label[i] == static_cast<uint8_t>(bml::dataset::Label::kGround))
        ground_worst = std::max(ground_worst, std::abs(p.z()));
      if (frame.label[i] != static_cast<uint8_t>(bml::dataset::Label::kHuman)) continue;
      ++human;
      double nearest = INFINITY;
      for (size_t k = 0; k < 24; ++k) {
        const double* j = &joints[(f * 24 + k) * 3];
        nearest = std::min(nearest, (p.head<3>() - Eigen::Vector3d(j[0], j[1], j[2])).norm());
      }
      human_worst = std::max(human_worst, nearest);
    }
    EXPECT_LT(ground_worst, 0.01) << "frame " << f;
    EXPECT_GT(human, 50u) << "frame " << f;
    EXPECT_LT(human_worst, 0.35) << "frame " << f;
    const auto own = bml::dataset::read_pcd(seq / "sensors" / "post" / "human" / fmt::format("{:06d}.pcd", f));
    EXPECT_EQ(own.size(), human);
    // Seen from behind: the post's returns lie farther from the primary sensor than the primary's.
    const auto front = bml::dataset::read_pcd(seq / "human" / fmt::format("{:06d}.pcd", f));
    const Eigen::Matrix4d world_from_primary = matrix(motion, "world_from_sensor");
    const Eigen::Vector3d primary = world_from_primary.block<3, 1>(0, 3);
    const auto mean_distance = [&](const bml::dataset::PointCloud& cloud, const Eigen::Matrix4d& to_world) {
      double sum = 0;
      for (size_t i = 0; i < cloud.size(); ++i)
        sum += ((to_world * Eigen::Vector4d(cloud.x[i], cloud.y[i], cloud.z[i], 1)).head<3>() - primary).norm();
      return sum / static_cast<double>(cloud.size());
    };
    ASSERT_GT(front.size(), 50u);
    EXPECT_GT(mean_distance(own, world_from_post), mean_distance(front, world_from_primary) + 0.1) << "frame " << f;
  }
  EXPECT_GT(scanned, 0);

  c.rig[0].sensor.rate_hz = 20;
  EXPECT_THROW(bml::sim::validate_generator_config(c), bml::InputError);
}

}  // namespace

namespace {

// The generator configs shipped in configs/ load and validate as they are.
TEST(Generator, ShippedConfigsValidate) {
  const char* src = std::getenv("BML_SOURCE_DIR");
  ASSERT_NE(src, nullptr) << "BML_SOURCE_DIR names the source tree";
  for (const char* name : {"generate.yaml", "hillside.yaml", "two_posts.yaml"}) {
    bml::sim::GeneratorConfig c;
    EXPECT_NO_THROW({
      bml::cfg::load(fs::path(src) / "configs" / name, {}, c);
      bml::sim::validate_generator_config(c);
    }) << name;
  }
  bml::sim::GeneratorConfig c;
  bml::cfg::load(fs::path(src) / "configs" / "two_posts.yaml", {}, c);
  ASSERT_EQ(c.rig.size(), 1u);
  EXPECT_EQ(c.rig[0].name, "far_post");
  EXPECT_EQ(c.scene.pedestrians.count, 3);
}

}  // namespace

namespace {

// drive: physics writes the simulated body as the ground truth, its distance to the motion per
// frame, and the crop that scans it.
TEST(Generator, PhysicsDrivenSubjectIsWrittenWithItsTrackingError) {
  const auto dir = bml::test::scratch_dir();
  auto c = small_config();
  c.dataset.sequences = 1;
  c.dataset.frames = 6;
  c.scene.subject.drive = "physics";
  ASSERT_TRUE(bml::sim::generate(c, options(dir / "d")).complete);
  const fs::path seq = dir / "d" / "seq_000000";
  const auto motion = bml::npy::load_npz(seq / "motion.npz");
  ASSERT_EQ(motion.at("tracking_error_m").shape, (std::vector<size_t>{6}));
  for (double e : motion.at("tracking_error_m").as_double()) {
    EXPECT_GT(e, 0.0);
    EXPECT_LT(e, 0.1);
  }
  // The joints are the FK of the written pose and translation.
  const auto layout = bml::scenes::sample_layout(c.scene, c.sensor, c.dataset.seed, 0);
  const auto poses = motion.at("poses").as_double(), trans = motion.at("trans").as_double();
  const auto joints = motion.at("joints_world").as_double();
  const auto skinner = bml::bodies::open_body()->skinner(layout.beta);
  for (size_t f = 0; f < 6; ++f) {
    const bml::bodies::Pose p = Eigen::Map<const Eigen::VectorXd>(&poses[72 * f], 72);
    const auto fk = skinner.pose(p, Eigen::Vector3d(trans[3 * f], trans[3 * f + 1], trans[3 * f + 2])).joints;
    for (int k = 0; k < 24; ++k) {
      const Eigen::Vector3d w = layout.world_from_body * fk.row(k).transpose();
      EXPECT_LT((w - Eigen::Vector3d(&joints[(f * 24 + k) * 3])).norm(), 1e-6) << "frame " << f << " joint " << k;
    }
    EXPECT_GT(bml::dataset::read_pcd(seq / "human" / fmt::format("{:06d}.pcd", f)).size(), 20u);
  }
}

}  // namespace
