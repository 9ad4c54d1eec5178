#include "bml/sim/occlusion_meter.hpp"

#include <gtest/gtest.h>

#include "bml/core/error.hpp"

#include "bml/bodies/procedural_motion.hpp"
#include "bml/core/npy.hpp"
#include "bml/scenes/layout.hpp"
#include "bml/sensors/sensor_spec.hpp"
#include "bml/sensors/sweep.hpp"
#include "bml/sensors/noise_model.hpp"
#include "bml/sim/generator.hpp"
#include "bml/testsupport/generated_dataset.hpp"
#include "bml/testsupport/shared_data.hpp"
#include "clear_view.hpp"

namespace {

TEST(OcclusionMeter, NoOccludersMeansNoOcclusionAndAWallOccludes) {
  bml::scenes::SceneSpec scene = bml::test::clear_view_scene();
  const bml::sensors::SensorSpec sensor = bml::test::clear_view_sensor();
  const auto layout = bml::scenes::sample_layout(scene, sensor, 5, 0);
  const auto body = bml::bodies::open_body();
  const auto motion = bml::test::idle_motion();
  const auto model = bml::sensors::resolve_sensor(sensor);
  const bml::sensors::FiringSchedule schedule(model);
  const auto pose = [&](double) { return layout.world_from_sensor; };

  bml::sim::World open(layout, body, motion, 500, 0.2, 0.5);
  bml::sim::OcclusionMeter meter(schedule, 4);
  const auto free = meter.measure(open, pose, 0, 0.0);
  EXPECT_GT(free.unoccluded, 50);
  EXPECT_EQ(free.visible, free.unoccluded);
  EXPECT_DOUBLE_EQ(free.ratio, 0.0);

  auto walled = layout;
  walled.occluders.push_back(bml::scenes::occluder_wall(scene, layout, 1.0));
  bml::sim::World blocked(walled, body, motion, 500, 0.2, 0.5);
  const auto half = meter.measure(blocked, pose, 0, 0.0);
  EXPECT_GT(half.ratio, 0.15);
  EXPECT_LT(half.ratio, 0.95);
  EXPECT_EQ(half.unoccluded, free.unoccluded);
  // Feet (parts 7, 8, 10, 11) are behind a 1 m wall; the head (15) is not.
  EXPECT_LT(half.part_visibility[10], 0.5);
  EXPECT_GT(half.part_visibility[15], 0.8);
}

// Measured inside a noisy sweep of the frame (the generator's way) or on its own, the counts are the
// same: the meter casts its own clean rays on each slice the sweep poses.
TEST(OcclusionMeter, InsideANoisySweepItCountsWhatItCountsAlone) {
  bml::scenes::SceneSpec scene = bml::test::clear_view_scene();
  const bml::sensors::SensorSpec sensor = bml::test::clear_view_sensor();
  auto layout = bml::scenes::sample_layout(scene, sensor, 5, 0);
  layout.occluders.push_back(bml::scenes::occluder_wall(scene, layout, 1.0));
  const auto model = bml::sensors::resolve_sensor(sensor);
  const bml::sensors::FiringSchedule schedule(model);
  const bml::sensors::NoiseModel noise(bml::sensors::NoiseConfig{}, model, 7);
  const auto pose = [&](double) { return layout.world_from_sensor; };
  bml::sim::World world(layout, bml::bodies::open_body(), bml::test::idle_motion(), 500, 0.2, 0.5);
  bml::sim::OcclusionMeter alone(schedule, 4), inside(schedule, 4);
  bml::sensors::Sweep sweep(schedule, &noise);
  for (uint64_t f = 0; f < 2; ++f) {
    const double t0 = static_cast<double>(f) * schedule.frame_period_s();
    bml::sensors::SweepOptions o;
    o.slices = 4;
    o.frame = f;
    o.start_time_s = t0;
    inside.begin(world, t0);
    o.after_slice = [&](const bml::sensors::SliceRays& rays) { inside.add(world, rays); };
    const auto& points = sweep.run(
        world.full(), [&](const bml::sensors::Slice& slice, bml::sensors::RayCaster&) { world.pose(slice); }, pose, o);
    EXPECT_GT(points.size(), 100u);
    const auto embedded = inside.finish();
    const auto own = alone.measure(world, pose, f, t0);
    EXPECT_GT(own.unoccluded, 50);
    EXPECT_GT(own.ratio, 0.15);
    EXPECT_EQ(embedded.visible, own.visible) << "frame " << f;
    EXPECT_EQ(embedded.unoccluded, own.unoccluded) << "frame " << f;
    for (int p = 0; p < 24; ++p) EXPECT_EQ(embedded.part_visibility[p], own.part_visibility[p]) << p;
  }
}

// The controller tests' scene: an OS1-64 (512 columns unless asked) with 4 slices, no clutter,
// the subject walking 5-8 m away.
bml::sim::GeneratorConfig controller_scenario(uint64_t seed, int sequences, int frames, int columns = 512) {
  bml::sim::GeneratorConfig c = bml::test::small_scenario(seed, sequences, frames, "os1-64");
  c.dataset.slices = 4;
  c.sensor.columns = columns;
  c.scene.clutter.count = 0;
  c.scene.subject.min_distance_m = 5;
  c.scene.subject.max_distance_m = 8;
  c.scene.subject.actions = {"walk"};
  c.scene.occlusion.probe_every = 2;
  return c;
}

// Generates `c` into a fresh scratch folder and returns every sequence's motion.npz.
std::vector<bml::npy::Archive> generated_motions(const bml::sim::GeneratorConfig& c) {
  bml::sim::GenerateOptions o;
  o.out = bml::test::scratch_dir() / "data";
  bml::sim::generate(c, o);
  std::vector<bml::npy::Archive> motions;
  for (int s = 0; s < c.dataset.sequences; ++s)
    motions.push_back(bml::npy::load_npz(o.out / bml::sim::sequence_name(static_cast<uint64_t>(s)) / "motion.npz"));
  return motions;
}

TEST(OcclusionController, ReachesTheTargetWithinTolerance) {
  bml::sim::GeneratorConfig c = controller_scenario(3, 2, 6);
  c.output.frame_pcd = true;
  c.scene.occlusion.target = 0.4;
  const auto motions = generated_motions(c);
  for (int s = 0; s < 2; ++s) {
    const auto& m = motions[static_cast<size_t>(s)];
    double mean = 0;
    const auto occ = m.at("occlusion").as_double();
    for (double v : occ) mean += v / occ.size();
    EXPECT_NEAR(mean, 0.4, 0.05) << "sequence " << s;
  }
}

// The passing mode hits its target too: a panel crossing the line of sight, its width bisected.
// Occlusion comes and goes with the panel, rather than holding steady as behind a wall.
TEST(OcclusionController, PassingPanelReachesTheTargetWithinTolerance) {
  bml::sim::GeneratorConfig c = controller_scenario(4, 2, 10);
  c.scene.occlusion.target = 0.3;
  c.scene.occlusion.mode = "passing";
  c.scene.occlusion.probe_every = 1;
  const auto motions = generated_motions(c);
  for (int s = 0; s < 2; ++s) {
    const auto& m = motions[static_cast<size_t>(s)];
    const auto occ = m.at("occlusion").as_double();
    double mean = 0, lo = 1, hi = 0;
    for (double v : occ) mean += v / occ.size(), lo = std::min(lo, v), hi = std::max(hi, v);
    EXPECT_NEAR(mean, 0.3, 0.05) << "sequence " << s;
    EXPECT_GT(hi - lo, 0.3) << "sequence " << s;
  }
}

// A schedule: no occlusion for 1.5 s, then 0.5; one wall per piece, each present in its piece only.
TEST(OcclusionController, ScheduleChangesTheTargetOverTime) {
  bml::sim::GeneratorConfig c = controller_scenario(5, 1, 30);
  c.scene.occlusion.schedule = {0.0, 0.0, 1.5, 0.5};
  const auto m = generated_motions(c).at(0);
  const auto occ = m.at("occlusion").as_double();
  const auto target = m.at("occlusion_target").as_double();
  const auto time = m.at("timestamps").as_double();
  ASSERT_EQ(occ.size(), 30u);
  double early = 0, late = 0;
  int ne = 0, nl = 0;
  for (size_t f = 0; f < 30; ++f) {
    EXPECT_EQ(target[f], time[f] < 1.5 ? 0.0 : 0.5) << f;
    (time[f] < 1.5 ? early : late) += occ[f];
    ++(time[f] < 1.5 ? ne : nl);
  }
  EXPECT_LT(early / ne, 0.05);
  EXPECT_NEAR(late / nl, 0.5, 0.07);
  for (const auto& bad : std::vector<std::vector<double>>{{0.5, 0.2}, {0.0, 0.2, 1.0}, {0.0, 0.2, 0.0, 0.3}, {0.0, 1.2}}) {
    c.scene.occlusion.schedule = bad;
    EXPECT_THROW(bml::scenes::validate(c.scene), bml::InputError);
  }
}

// Mode joints: a panel keeps itself between the sensor and the left arm while the subject walks:
// the arm stays hidden all along, the legs and head stay in view.
TEST(OcclusionController, JointsModeHidesTheChosenJointsForTheWholeSequence) {
  bml::sim::GeneratorConfig c = controller_scenario(6, 1, 20, 1024);
  c.scene.subject.max_distance_m = 7;
  c.scene.occlusion.mode = "joints";
  c.scene.occlusion.joints = {"left_elbow", "left_wrist", "left_hand"};
  c.scene.occlusion.target = 0.15;
  bml::scenes::validate(c.scene);
  const auto m = generated_motions(c).at(0);
  const auto occ = m.at("occlusion").as_double();
  const auto vis = m.at("part_visibility").as_double();
  double mean = 0;
  for (double v : occ) mean += v / occ.size();
  EXPECT_NEAR(mean, 0.15, 0.05);
  // Per body part, the mean visibility over the frames where it has returns at all.
  const auto seen = [&](int part) {
    double sum = 0;
    int n = 0;
    for (size_t f = 0; f < occ.size(); ++f)
      if (vis[f * 24 + part] >= 0) sum += vis[f * 24 + part], ++n;
    return n ? sum / n : -1.0;
  };
  EXPECT_LT(seen(20), 0.3);  // left wrist
  EXPECT_LT(seen(18), 0.4);  // left elbow
  EXPECT_GT(seen(5), 0.8);   // right knee
  EXPECT_GT(seen(15), 0.8);  // head
  c.scene.occlusion.joints = {"left_paw"};
  EXPECT_THROW(bml::scenes::validate(c.scene), bml::InputError);
}

}  // namespace
