#include "bml/sim/human_segmenter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bml/core/config.hpp"
#include "bml/core/error.hpp"
#include "bml/core/npy.hpp"
#include "bml/dataset/pcd_io.hpp"
#include "bml/scenes/scene_spec.hpp"
#include "bml/sim/generator.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace fs = std::filesystem;

namespace {

// One generated sequence read back: scans, their times, the mount, the subject's pelvis and the
// measured occlusion per frame.
struct Sequence {
  std::vector<bml::dataset::PointCloud> frames;
  std::vector<double> times, occlusion;
  Eigen::Isometry3d world_from_sensor = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> pelvis;
};

// A walking subject `near`-`far` m from an OS1-64 with `columns` columns, whole scans written.
bml::sim::GeneratorConfig scenario(uint64_t seed, int frames, double near, double far, int columns = 1024) {
  bml::sim::GeneratorConfig c;
  c.dataset.seed = seed;
  c.dataset.sequences = 1;
  c.dataset.frames = frames;
  c.dataset.slices = 8;
  c.sensor.model = "os1-64";
  c.sensor.columns = columns;
  c.scene.subject.min_distance_m = near;
  c.scene.subject.max_distance_m = far;
  c.scene.subject.actions = {"walk"};
  c.scene.subject.motion_fps = 30;
  c.output.frame_pcd = true;
  c.output.human_pcd = false;
  return c;
}

Sequence generate(const bml::sim::GeneratorConfig& c) {
  bml::sim::GenerateOptions o;
  o.out = bml::test::scratch_dir() / "data";
  o.resolved_config_yaml = "dataset: {}\n";
  bml::sim::generate(c, o);
  const fs::path dir = o.out / bml::sim::sequence_name(0);
  const auto motion = bml::npy::load_npz(dir / "motion.npz");
  Sequence s;
  const auto m = motion.at("world_from_sensor").as_double();
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) s.world_from_sensor.matrix()(r, k) = m[static_cast<size_t>(4 * r + k)];
  s.times = motion.at("timestamps").as_double();
  s.occlusion = motion.at("occlusion").as_double();
  const auto joints = motion.at("joints_world").as_double();
  for (size_t f = 0; f < s.times.size(); ++f) {
    s.pelvis.emplace_back(joints[f * 72], joints[f * 72 + 1], joints[f * 72 + 2]);
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.pcd", f);
    s.frames.push_back(bml::dataset::read_pcd(dir / "frames" / name));
  }
  return s;
}

// What the segmenter returned for each frame, and where its track was.
struct Track {
  std::vector<std::vector<uint32_t>> picked;
  std::vector<Eigen::Vector3d> position;
};

Track run(const Sequence& s, size_t first = 0) {
  bml::sim::HumanSegmenter segmenter({}, s.pelvis[first]);
  Track r;
  for (size_t f = first; f < s.frames.size(); ++f) {
    r.picked.push_back(segmenter.next(s.frames[f], s.world_from_sensor, s.times[f]));
    r.position.push_back(segmenter.position());
    EXPECT_EQ(segmenter.found(), !r.picked.back().empty());
  }
  return r;
}

// Precision and recall against the human label averaged over the frames from `first` on where the
// subject has at least 20 points; `missed`: such frames returning nothing; `off`: the largest
// horizontal distance between the track and the pelvis.
struct Score {
  double precision = 0, recall = 0, off = 0;
  int frames = 0, missed = 0;
};

Score score(const Sequence& s, const Track& r, size_t first = 0) {
  Score out;
  for (size_t f = first; f < s.frames.size(); ++f) {
    const auto& cloud = s.frames[f];
    const auto& picked = r.picked[f - first];
    size_t human = 0, hit = 0;
    for (uint8_t l : cloud.label) human += l == 1;
    for (uint32_t i : picked) hit += cloud.label[i] == 1;
    if (human < 20) continue;
    ++out.frames;
    if (picked.empty()) {
      ++out.missed;
    } else {
      out.precision += static_cast<double>(hit) / picked.size();
      out.off = std::max(out.off, (r.position[f - first] - s.pelvis[f]).head<2>().norm());
    }
    out.recall += static_cast<double>(hit) / human;
  }
  if (out.frames > 0) {
    out.precision /= out.frames;
    out.recall /= out.frames;
  }
  return out;
}

Score report(const std::string& name, const Score& r) {
  std::printf("[segmenter] %s: precision %.3f recall %.3f over %d frames, %d missed, track within %.2f m\n",
              name.c_str(), r.precision, r.recall, r.frames, r.missed, r.off);
  return r;
}

void expect_found(const Score& r, int frames, double precision, double recall) {
  EXPECT_GE(r.frames, frames);
  EXPECT_EQ(r.missed, 0);
  EXPECT_GE(r.precision, precision);
  EXPECT_GE(r.recall, recall);
  EXPECT_LT(r.off, 0.35);
}

// A person-sized pillar 1.5 m beside the subject's path, on the side away from the sensor: a
// person-like cluster in the clustered region that the tracker must not take.
bml::scenes::OccluderSpec decoy_beside(const Sequence& s) {
  const Eigen::Vector2d first = s.pelvis.front().head<2>(), last = s.pelvis.back().head<2>();
  const Eigen::Vector2d sight = (first - s.world_from_sensor.translation().head<2>()).normalized();
  Eigen::Vector2d along = last - first;
  if (along.norm() < 0.3) along = Eigen::Vector2d(-sight.y(), sight.x());
  Eigen::Vector2d side = Eigen::Vector2d(-along.y(), along.x()).normalized();
  if (side.dot(sight) < 0) side = -side;
  const Eigen::Vector2d at = 0.5 * (first + last) + 1.5 * side;
  bml::scenes::OccluderSpec pillar;
  pillar.kind = "pillar";
  pillar.size_m = {0.4, 0.4, 1.7};
  pillar.position_m = {at.x(), at.y(), 0.0};
  return pillar;
}

TEST(HumanSegmenter, FindsAWalkingSubjectAmongClutter) {
  for (uint64_t seed : {3u, 8u}) {
    auto c = scenario(seed, 12, 6, 15);
    c.scene.occluders.push_back(decoy_beside(generate(c)));
    const Sequence s = generate(c);
    // The decoy stays clear of the subject and shows in the scans.
    const Eigen::Vector2d decoy(c.scene.occluders[0].position_m[0], c.scene.occluders[0].position_m[1]);
    double apart = 1e9;
    for (const auto& p : s.pelvis) apart = std::min(apart, (p.head<2>() - decoy).norm());
    ASSERT_GT(apart, 1.2);
    size_t decoy_points = 0;
    const auto& cloud = s.frames.front();
    for (size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3d w = s.world_from_sensor * Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]);
      decoy_points += cloud.label[i] == 3 && (w.head<2>() - decoy).norm() < 0.5;
    }
    ASSERT_GT(decoy_points, 20u);
    expect_found(report("open scene, seed " + std::to_string(seed), score(s, run(s))), 12, 0.97, 0.95);
  }
}

TEST(HumanSegmenter, FindsTheUpperBodyBehindAWall) {
  for (uint64_t seed : {7u, 11u}) {
    auto c = scenario(seed, 10, 6, 10);
    c.scene.clutter.count = 0;
    c.scene.occlusion.target = 0.4;
    c.scene.occlusion.probe_every = 3;
    const Sequence s = generate(c);
    // The wall hides the lower body and the ground around the feet.
    double occlusion = 0;
    size_t ground_near_feet = 0;
    for (size_t f = 0; f < s.frames.size(); ++f) {
      occlusion += s.occlusion[f] / s.frames.size();
      const auto& cloud = s.frames[f];
      for (size_t i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3d w = s.world_from_sensor * Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]);
        ground_near_feet += cloud.label[i] == 2 && (w - s.pelvis[f]).head<2>().norm() < 1.0;
      }
    }
    EXPECT_GT(occlusion, 0.3);
    EXPECT_LE(ground_near_feet, 5u);
    std::printf("[segmenter] wall seed %d: mean occlusion %.2f, %zu ground points within 1 m of the pelvis\n",
                static_cast<int>(seed), occlusion, ground_near_feet);
    expect_found(report("lower body behind a wall, seed " + std::to_string(seed), score(s, run(s))), 10, 0.97,
                 0.95);
  }
}

TEST(HumanSegmenter, FindsTheSubjectOnASlope) {
  auto c = scenario(11, 10, 6, 12);
  c.scene.ground.kind = "slope";
  c.scene.ground.slope_deg = 15;
  c.scene.ground.slope_azimuth_deg = 30;
  const Sequence s = generate(c);
  expect_found(report("15 degree slope", score(s, run(s))), 10, 0.97, 0.93);
}

TEST(HumanSegmenter, FindsTheSubjectOnUnevenGround) {
  auto c = scenario(12, 10, 6, 12);
  c.scene.ground.kind = "heightfield";
  c.scene.ground.amplitude_m = 0.3;
  c.scene.ground.wavelength_m = 6;
  const Sequence s = generate(c);
  expect_found(report("heightfield +-0.3 m", score(s, run(s))), 10, 0.95, 0.85);
}

TEST(HumanSegmenter, DroppedFramesAreEmptyAndTheNextFramesReacquire) {
  Sequence s = generate(scenario(4, 12, 6, 10, 512));
  for (size_t f = 3; f < 7; ++f) s.frames[f] = bml::dataset::PointCloud{};
  const Track r = run(s);
  for (size_t f = 3; f < 7; ++f) EXPECT_TRUE(r.picked[f].empty()) << f;
  // Coasting: the prediction keeps moving with the subject.
  EXPECT_LT((r.position[6] - s.pelvis[6]).head<2>().norm(), 0.5);
  Track after;
  after.picked.assign(r.picked.begin() + 7, r.picked.end());
  after.position.assign(r.position.begin() + 7, r.position.end());
  expect_found(report("after four dropped frames", score(s, after, 7)), 5, 0.97, 0.9);
}

TEST(HumanSegmenter, SameInputGivesTheSameIndices) {
  const Sequence s = generate(scenario(4, 4, 6, 10, 512));
  const Track a = run(s), b = run(s);
  EXPECT_EQ(a.picked, b.picked);
  EXPECT_FALSE(a.picked.back().empty());
}

TEST(HumanSegmenter, RefusesBadOptions) {
  bml::sim::SegmenterOptions o;
  o.cell_m = 0;
  EXPECT_THROW(bml::sim::HumanSegmenter(o, Eigen::Vector3d::Zero()), bml::InputError);
  o = {};
  o.min_height_m = 3;
  EXPECT_THROW(bml::sim::HumanSegmenter(o, Eigen::Vector3d::Zero()), bml::InputError);
  o = {};
  o.min_cluster_points = 0;
  EXPECT_THROW(bml::sim::validate(o), bml::InputError);
  o = {};
  o.cell_m = 1e-4;
  EXPECT_THROW(bml::sim::validate(o), bml::InputError);
  // The schema's ranges hold for options built in C++: named, NaN included.
  for (double bad : {0.0, -1.0, double(NAN)}) {
    o = {};
    o.max_gate_m = bad;
    try {
      bml::sim::validate(o);
      ADD_FAILURE() << "max_gate_m " << bad << " accepted";
    } catch (const bml::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("max_gate_m"), std::string::npos) << e.what();
    }
  }
  o = {};
  o.foot_floor_m = -0.1;
  EXPECT_THROW(bml::sim::validate(o), bml::InputError);
  EXPECT_THROW(bml::sim::HumanSegmenter({}, Eigen::Vector3d(NAN, 0, 0)), bml::InputError);
  EXPECT_NO_THROW(bml::sim::validate({}));
  // The config schema reads the fields and checks their ranges.
  o = {};
  bml::cfg::read(bml::cfg::parse("cell_m: 0.4\nmax_width_m: 1.2\n", "segmenter.yaml"), o);
  EXPECT_DOUBLE_EQ(o.cell_m, 0.4);
  EXPECT_DOUBLE_EQ(o.max_width_m, 1.2);
  EXPECT_THROW(bml::cfg::read(bml::cfg::parse("cluster_tolerance_m: 0\n", "segmenter.yaml"), o),
               bml::InputError);
}

TEST(HumanSegmenter, CostPerFrameOnAnOs1_128Scan) {
  // Walls all around, so that nearly every ray returns.
  auto c = scenario(6, 3, 8, 12);
  c.sensor.model = "os1-128";
  c.sensor.columns = 1024;
  for (int k = 0; k < 4; ++k) {
    bml::scenes::OccluderSpec wall;
    wall.kind = "wall";
    wall.size_m = {0.3, 42, 20};
    const double a = k * M_PI / 2;
    wall.position_m = {20 * std::cos(a), 20 * std::sin(a), 0};
    wall.yaw_deg = k * 90;
    c.scene.occluders.push_back(wall);
  }
  const Sequence s = generate(c);
  // Milliseconds per frame tracking from `start`; `found` counts the frames with a result.
  const auto time = [&](const Eigen::Vector3d& start, size_t& found) {
    bml::sim::HumanSegmenter segmenter({}, start);
    constexpr int kRepeats = 20;
    found = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < kRepeats; ++k)
      for (size_t f = 0; f < s.frames.size(); ++f)
        found += !segmenter.next(s.frames[f], s.world_from_sensor, s.times[f] + k * 0.3).empty();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
           (kRepeats * s.frames.size());
  };
  size_t found = 0, found_lost = 0;
  const double tracked = time(s.pelvis.front(), found);
  // Lost: nobody near the start (4 m nearer the sensor), the gate at its widest.
  Eigen::Vector3d empty = s.pelvis.front();
  empty.head<2>() *= 1.0 - 4.0 / empty.head<2>().norm();
  const double lost = time(empty, found_lost);
  std::printf("[segmenter] %zu points per scan: %.2f ms per frame tracking, %.2f ms lost\n",
              s.frames.front().size(), tracked, lost);
  RecordProperty("ms_per_frame", std::to_string(tracked));
  EXPECT_GT(s.frames.front().size(), 120000u);
  EXPECT_EQ(found, 60u);
}

}  // namespace
