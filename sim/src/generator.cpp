#include "bml/sim/generator.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <bml/bodies/heading.hpp>
#include <bml/bodies/procedural_motion.hpp>
#include <bml/bodies/retarget.hpp>
#include <bml/bodies/skeleton.hpp>
#include <bml/core/error.hpp>
#include <bml/core/files.hpp>
#include <bml/core/hash.hpp>
#include <bml/core/limits.hpp>
#include <bml/core/manifest.hpp>
#include <bml/core/npy.hpp>
#include <bml/core/progress.hpp>
#include <bml/core/rng.hpp>
#include <bml/dataset/exr_io.hpp>
#include <bml/dataset/kitti_io.hpp>
#include <bml/dataset/pcd_io.hpp>
#include <bml/scenes/layout.hpp>
#include <bml/sensors/range_image.hpp>
#include <bml/sim/occlusion_meter.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <mutex>
#include <nlohmann/json.hpp>

namespace bml::sim {
namespace fs = std::filesystem;
using nlohmann::json;

std::string sequence_name(uint64_t index) {
  return fmt::format("seq_{:06d}", index);
}

void validate_generator_config(const GeneratorConfig& c) {
  scenes::validate(c.scene);
  const sensors::SensorModel model = sensors::resolve_sensor(c.sensor);
  const auto& noise = c.sensor.noise;
  const int64_t sub_rays = noise.enabled && noise.footprint ? 1 + 6 * noise.footprint_rings : 1;
  const int64_t rays = static_cast<int64_t>(model.beams.size()) * model.pattern.columns * sub_rays;
  if (rays > c.limits.max_rays_per_frame)
    throw InputError(fmt::format("limits.max_rays_per_frame: the sensor casts {} rays per frame ({} beams x {} "
                                 "columns x {} sub-rays), over the cap of {}",
                                 rays, model.beams.size(), model.pattern.columns, sub_rays,
                                 c.limits.max_rays_per_frame));
  scenes::validate(c.rig);
  for (size_t i = 0; i < c.rig.size(); ++i) {
    const sensors::SensorModel m = sensors::resolve_sensor(c.rig[i].sensor);
    const double period = sensors::FiringSchedule(model).frame_period_s();
    const double own = sensors::FiringSchedule(m).frame_period_s();
    if (std::abs(own - period) > 1e-9 * period)
      throw InputError(fmt::format("rig.{}.sensor.rate_hz: {} scans at {:.6g} Hz, the primary sensor at {:.6g} Hz; a "
                                   "rig shares the primary's rate",
                                   i, c.rig[i].name, 1.0 / own, 1.0 / period));
    const auto& n = c.rig[i].sensor.noise;
    const int64_t subs = n.enabled && n.footprint ? 1 + 6 * n.footprint_rings : 1;
    const int64_t r = static_cast<int64_t>(m.beams.size()) * m.pattern.columns * subs;
    if (r > c.limits.max_rays_per_frame)
      throw InputError(fmt::format("limits.max_rays_per_frame: rig sensor {} casts {} rays per frame, over the cap of {}",
                                   c.rig[i].name, r, c.limits.max_rays_per_frame));
  }
  if (c.dataset.frames > c.limits.max_frames)
    throw InputError(fmt::format("dataset.frames: {} frames per sequence, over limits.max_frames {}", c.dataset.frames,
                                 c.limits.max_frames));
  (void)sensors::sensor_mount(c.sensor);
  validate(c.crop.segmenter);
  (void)bodies::load_body(c.scene.subject.body);
  for (const auto& a : c.scene.subject.actions) (void)bodies::parse_action(a);
  if (c.scene.pedestrians.count > 0) {
    (void)bodies::load_body(c.scene.pedestrians.body);
    for (const auto& a : c.scene.pedestrians.actions) (void)bodies::parse_action(a);
  }
  if (c.scene.occlusion.target >= 0 && c.scene.occlusion.target > 0.9)
    throw InputError("scene.occlusion.target: must be at most 0.9");
}

namespace {

// Drop flags: a burst starts with `probability` and lasts a geometric number of frames.
std::vector<uint8_t> drop_flags(const scenes::DropSpec& spec, int frames, uint64_t seed, uint64_t index) {
  std::vector<uint8_t> dropped(static_cast<size_t>(frames), 0);
  if (spec.probability <= 0) return dropped;
  Stream s(seed, index, "frames/drops");
  for (int f = 0; f < frames;) {
    if (s.uniform() < spec.probability) {
      do dropped[static_cast<size_t>(f++)] = 1;
      while (f < frames && s.uniform() >= 1.0 / spec.mean_burst);
    } else {
      ++f;
    }
  }
  return dropped;
}

bodies::MotionClip subject_motion(const GeneratorConfig& c, const bodies::Skinner& skinner, double seconds,
                                  uint64_t index) {
  const auto& s = c.scene.subject;
  // Feet are planted with the sole, not the foot joint, on the ground.
  const bodies::Joints& rest = skinner.rest_joints();
  const double foot = bodies::foot_joint_height(rest, skinner.rest_vertices());
  if (s.motion == "bvh") {
    bodies::RetargetOptions o;
    o.rest_joints = rest;
    o.foot_joint_height = foot;
    o.fps = s.motion_fps;
    return bodies::load_bvh_motion(s.motion_file.resolved, o).clip;
  }
  bodies::ProceduralOptions o;
  o.fps = s.motion_fps;
  o.duration = seconds;
  o.path = bodies::parse_path(s.path);
  for (const auto& a : s.actions) o.actions.push_back(bodies::parse_action(a));
  o.rest_joints = rest;
  o.foot_joint_height = foot;
  return bodies::procedural_motion(o, c.dataset.seed, index).clip;
}

// Each pedestrian's body and motion: procedural with its own seed, or the shared BVH file from the
// pedestrian's offset on.
std::vector<PedestrianMotion> pedestrian_motions(const GeneratorConfig& c, const scenes::Layout& layout,
                                                 double seconds, uint64_t index) {
  const auto& ps = c.scene.pedestrians;
  std::vector<PedestrianMotion> out;
  if (layout.pedestrians.empty()) return out;
  const auto body = bodies::load_body(ps.body);
  std::optional<bodies::MotionClip> file;
  for (size_t k = 0; k < layout.pedestrians.size(); ++k) {
    const auto& w = layout.pedestrians[k];
    const bodies::Skinner skinner = body->skinner(w.beta);
    const bodies::Joints& rest = skinner.rest_joints();
    const double foot = bodies::foot_joint_height(rest, skinner.rest_vertices());
    if (ps.motion == "bvh") {
      if (!file) {
        bodies::RetargetOptions o;
        o.rest_joints = rest;
        o.foot_joint_height = foot;
        o.fps = c.scene.subject.motion_fps;
        file = bodies::load_bvh_motion(ps.motion_file.resolved, o).clip;
      }
      const int first = std::clamp(static_cast<int>(std::lround(w.time_offset_s * file->fps)), 0,
                                   std::max(0, file->frames() - 1 - static_cast<int>(seconds * file->fps)));
      out.push_back({body, bodies::setting_off_forward(bodies::slice(*file, first, file->frames() - first))});
      continue;
    }
    bodies::ProceduralOptions o;
    o.fps = c.scene.subject.motion_fps;
    o.duration = seconds;
    o.path = bodies::parse_path(ps.path);
    for (const auto& a : ps.actions) o.actions.push_back(bodies::parse_action(a));
    o.rest_joints = rest;
    o.foot_joint_height = foot;
    const uint64_t seed = hash64("pedestrians/" + std::to_string(k), c.dataset.seed);
    out.push_back({body, bodies::setting_off_forward(bodies::procedural_motion(o, seed, index).clip)});
  }
  return out;
}

// A sensor of the rig during one sequence: model, timing, noise of its own stream, sweep,
// occlusion meter and mount, and its per-frame records.
struct RigRun {
  std::string name;
  sensors::SensorModel model;
  sensors::FiringSchedule schedule;
  sensors::NoiseModel noise;
  sensors::Sweep sweep;
  OcclusionMeter meter;
  Eigen::Isometry3d world_from_sensor;
  std::vector<double> occlusion;
  std::vector<int64_t> points, human_points;

  RigRun(const scenes::RigSensorSpec& spec, const scenes::Layout& layout, uint64_t seed, uint64_t index, int slices)
      : name(spec.name),
        model(sensors::resolve_sensor(spec.sensor)),
        schedule(model),
        noise(spec.sensor.noise, model, hash64("rig/" + spec.name + "/" + std::to_string(index), seed)),
        sweep(schedule, &noise),
        meter(schedule, slices),
        world_from_sensor(scenes::rig_mount(spec, layout)) {}
};

dataset::PointCloud to_cloud(const sensors::PointFrame& f) {
  dataset::PointCloud c;
  c.resize(f.size());
  for (size_t i = 0; i < f.size(); ++i) {
    c.x[i] = f.x[i];
    c.y[i] = f.y[i];
    c.z[i] = f.z[i];
    c.intensity[i] = f.intensity[i];
    c.t[i] = static_cast<float>(f.t[i]);
    c.ring[i] = f.ring[i];
    c.label[i] = f.semantic[i];
    c.part[i] = f.body_part[i];
    c.instance[i] = f.instance[i];
  }
  return c;
}

std::vector<double> matrix_values(const Eigen::Isometry3d& t) {
  std::vector<double> v(16);
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) v[static_cast<size_t>(4 * r + k)] = t.matrix()(r, k);
  return v;
}

// One piece of the occlusion schedule (the whole sequence without one): its target from `from`
// (s) until `until`, and the bisection of its occluder's size.
struct ControlPiece {
  double from = -INFINITY, until = INFINITY, target = 0;
  double lo = 0, hi = 0, size = 0;  // bracket, and the size probed now
  double best = 0, best_mean = -1;  // the size whose mean came closest
  bool done = false;
};

std::vector<ControlPiece> control_pieces(const scenes::SceneSpec& scene) {
  const auto& o = scene.occlusion;
  const double limit = scenes::controlled_size_limit(scene);
  std::vector<ControlPiece> pieces;
  if (o.schedule.empty()) {
    if (o.target >= 0) pieces.push_back({-INFINITY, INFINITY, o.target, 0, limit});
    return pieces;
  }
  for (size_t k = 0; k + 1 < o.schedule.size(); k += 2)
    pieces.push_back({k == 0 ? -INFINITY : o.schedule[k], k + 2 < o.schedule.size() ? o.schedule[k + 2] : INFINITY,
                      o.schedule[k + 1], 0, limit});
  return pieces;
}

SubjectDrive subject_drive(const scenes::SubjectSpec& s) {
  return {s.drive == "physics", s.tracking_hz, s.root_tracking_hz};
}

// The world for one sequence, with each piece's controlled occluder at `sizes[k]` (when > 0),
// present during its piece only.
std::unique_ptr<World> make_world(const GeneratorConfig& c, scenes::Layout layout,
                                  const std::shared_ptr<const bodies::BodyModel>& body,
                                  const bodies::MotionClip& motion, const std::vector<PedestrianMotion>& walkers,
                                  const std::vector<ControlPiece>& pieces,
                                  const std::vector<double>& sizes,
                                  const std::vector<std::pair<double, Eigen::Vector3d>>& targets) {
  for (size_t k = 0; k < pieces.size(); ++k) {
    if (sizes[k] <= 0) continue;
    scenes::Occluder o = scenes::controlled_occluder(c.scene, layout, sizes[k], targets);
    if (pieces.size() > 1) {
      o.name += "_" + std::to_string(k);
      o.from_s = pieces[k].from;
      o.until_s = pieces[k].until;
    }
    layout.occluders.push_back(o);
  }
  return std::make_unique<World>(layout, body, motion, c.scene.physics_hz, c.scene.ground_reflectivity,
                                 c.scene.subject.reflectivity, walkers, subject_drive(c.scene.subject));
}

}  // namespace

GenerateTimings& GenerateTimings::operator+=(const GenerateTimings& o) {
  setup += o.setup;
  control += o.control;
  world += o.world;
  cast += o.cast;
  occlusion += o.occlusion;
  write += o.write;
  return *this;
}

namespace {

// Adds the seconds since construction (or the last lap) to the chosen field.
class Lap {
 public:
  Lap() : last_(std::chrono::steady_clock::now()) {}
  void to(double& field) {
    const auto now = std::chrono::steady_clock::now();
    field += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_;
};

}  // namespace

int generate_sequence(const GeneratorConfig& c, uint64_t index, const fs::path& dir,
                      GenerateTimings* timings) {
  GenerateTimings local;
  GenerateTimings& tm_ = timings ? *timings : local;
  Lap lap;
  const uint64_t seed = c.dataset.seed;
  const sensors::SensorModel model = sensors::resolve_sensor(c.sensor);
  const sensors::FiringSchedule schedule(model);
  const sensors::NoiseModel noise(c.sensor.noise, model, hash64(std::to_string(index), seed));
  const scenes::Layout layout = scenes::sample_layout(c.scene, c.sensor, seed, index);
  const auto body = bodies::load_body(c.scene.subject.body);
  const double period = schedule.frame_period_s();
  const int frames = c.dataset.frames;
  const bodies::MotionClip motion =
      subject_motion(c, body->skinner(layout.beta), (frames + 1) * period, index);
  const std::vector<PedestrianMotion> walkers = pedestrian_motions(c, layout, (frames + 1) * period, index);
  const auto sensor_pose = [&](double) { return layout.world_from_sensor; };

  lap.to(tm_.setup);
  // Controlled occlusion: per piece of the schedule, bisect its occluder's size until the mean of
  // its probed frames hits its target (all pieces at once, each in its own time window).
  std::vector<ControlPiece> pieces = control_pieces(c.scene);
  // Mode joints: the chosen joints' centre, four times per frame, for the panel to follow.
  std::vector<std::pair<double, Eigen::Vector3d>> targets;
  if (!pieces.empty() && c.scene.occlusion.mode == "joints") {
    const World free(layout, body, motion, c.scene.physics_hz, c.scene.ground_reflectivity, c.scene.subject.reflectivity,
                     walkers);
    for (int q = 0; q <= 4 * frames; ++q) {
      const double t = 0.25 * q * period;
      const bodies::Joints j = free.target_joints_world(t);
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (const auto& name : c.scene.occlusion.joints) centre += j.row(bodies::joint_index(name)).transpose();
      targets.emplace_back(t, centre / static_cast<double>(c.scene.occlusion.joints.size()));
    }
  }
  const auto piece_of = [&](double t) {
    for (size_t k = 0; k < pieces.size(); ++k)
      if (t >= pieces[k].from && t < pieces[k].until) return k;
    return pieces.size();
  };
  std::vector<int> probes;  // every probe_every-th frame, and each piece's first frame
  for (int f = 0; f < frames; ++f)
    if (f % c.scene.occlusion.probe_every == 0 || (f > 0 && piece_of(f * period) != piece_of((f - 1) * period)))
      probes.push_back(f);
  for (int it = 0; it < 10 && !pieces.empty(); ++it) {
    std::vector<double> sizes;
    for (auto& p : pieces) {
      if (!p.done) p.size = it == 0 ? 0.0 : 0.5 * (p.lo + p.hi);
      sizes.push_back(p.done ? p.best : p.size);
    }
    auto w = make_world(c, layout, body, motion, walkers, pieces, sizes, targets);
    OcclusionMeter meter(schedule, std::min(c.dataset.slices, 8));
    std::vector<double> sum(pieces.size(), 0.0);
    std::vector<int> n(pieces.size(), 0);
    for (int f : probes) {
      const size_t k = piece_of(f * period);
      const double r = meter.measure(*w, sensor_pose, static_cast<uint64_t>(f), f * period).ratio;
      if (k < pieces.size()) sum[k] += r, ++n[k];
    }
    bool all_done = true;
    for (size_t k = 0; k < pieces.size(); ++k) {
      ControlPiece& p = pieces[k];
      if (p.done) continue;
      const double mean = n[k] ? sum[k] / n[k] : 0.0;
      if (it == 0 && mean >= p.target) {
        p.best = 0, p.best_mean = mean, p.done = true;
        continue;
      }
      if (std::abs(mean - p.target) < std::abs(p.best_mean - p.target) || p.best_mean < 0)
        p.best = p.size, p.best_mean = mean;
      if (std::abs(mean - p.target) <= c.scene.occlusion.tolerance / 2) {
        p.done = true;
        continue;
      }
      (mean < p.target ? p.lo : p.hi) = p.size;
      all_done = false;
    }
    if (all_done) break;
  }
  std::vector<double> sizes;
  for (const auto& p : pieces) sizes.push_back(p.best);
  const double wall = pieces.size() == 1 ? pieces[0].best : 0.0;

  lap.to(tm_.control);
  auto world = make_world(c, layout, body, motion, walkers, pieces, sizes, targets);
  OcclusionMeter meter(schedule, c.dataset.slices);
  sensors::Sweep sweep(schedule, &noise);
  const std::vector<uint8_t> dropped = drop_flags(c.scene.frame_drops, frames, seed, index);

  fs::create_directories(dir / "frames");
  if (c.output.human_pcd) fs::create_directories(dir / "human");
  if (c.output.kitti_bin) fs::create_directories(dir / "kitti");
  if (c.output.range_exr) fs::create_directories(dir / "range");

  std::vector<std::unique_ptr<RigRun>> rig;
  for (const auto& r : c.rig) {
    rig.push_back(std::make_unique<RigRun>(r, layout, seed, index, c.dataset.slices));
    if (c.output.frame_pcd) fs::create_directories(dir / "sensors" / r.name / "frames");
    if (c.output.human_pcd) fs::create_directories(dir / "sensors" / r.name / "human");
  }

  // The label-free crop starts where the subject stands at t = 0, like a user's click.
  std::optional<HumanSegmenter> segmenter;
  if (c.crop.method == "segmented") segmenter.emplace(c.crop.segmenter, world->joints_world(0.0).row(0).transpose());
  std::vector<double> crop_precision, crop_recall;

  std::vector<double> poses, trans, joints, joints_world, times, occlusion, visibility, walker_joints, tracking;
  std::vector<int64_t> points, human_points;
  // The sequence's files (relative paths) with their sizes and checksums.
  std::vector<std::pair<std::string, FileRecord>> files;
  const auto written = [&](const std::string& rel) {
    files.emplace_back(rel, FileRecord{fs::file_size(dir / rel), sha256_file(dir / rel)});
  };
  const auto pcd = [&](const std::string& rel, const dataset::PointCloud& scan) {
    files.emplace_back(rel, dataset::write_pcd(dir / rel, scan));
  };
  for (int f = 0; f < frames; ++f) {
    const double t0 = f * period, tm = t0 + 0.5 * period;
    sensors::SweepOptions o;
    o.slices = std::max(1, c.dataset.slices);
    o.per_column = c.dataset.slices == 0;
    o.frame = static_cast<uint64_t>(f);
    o.start_time_s = t0;
    // The occlusion meter casts its clean rays on each slice's posed world.
    double world_s = 0, occlusion_s = 0;
    meter.begin(*world, t0);
    o.after_slice = [&](const sensors::SliceRays& rays) {
      Lap m;
      meter.add(*world, rays);
      m.to(occlusion_s);
    };
    const sensors::PointFrame& frame = sweep.run(
        world->full(),
        [&](const sensors::Slice& slice, sensors::RayCaster&) {
          Lap w;
          world->pose(slice);
          w.to(world_s);
        },
        sensor_pose, o);
    const OcclusionSample occ = meter.finish();
    dataset::PointCloud cloud = to_cloud(frame);
    sensors::RangeImage range_image;
    if (c.output.range_exr) range_image = sensors::make_range_image(frame, model);
    lap.to(tm_.cast);
    tm_.cast -= world_s + occlusion_s;
    tm_.world += world_s;
    tm_.occlusion += occlusion_s;
    if (static_cast<int64_t>(cloud.size()) > c.limits.max_points_per_frame)
      throw ResourceError(fmt::format("{}: frame {} holds {} points, over limits.max_points_per_frame {}",
                                      dir.string(), f, cloud.size(), c.limits.max_points_per_frame));
    check_memory(fmt::format("{}: frame {}", dir.string(), f));
    // A dropped frame keeps its slot and its ground truth, with no points.
    if (dropped[static_cast<size_t>(f)]) cloud = dataset::PointCloud{};

    const std::string stem = fmt::format("{:06d}", f);
    if (c.output.frame_pcd) {
      pcd("frames/" + stem + ".pcd", cloud);
    }
    dataset::PointCloud human = cloud.select(dataset::Label::kHuman);
    if (segmenter) {
      // Scored against the labels: precision of the crop, recall of the subject's points (NaN: undefined).
      const size_t truth = human.size();
      human = cloud.subset(segmenter->next(cloud, layout.world_from_sensor, t0));
      const auto hits = static_cast<double>(
          std::count(human.label.begin(), human.label.end(), static_cast<uint8_t>(dataset::Label::kHuman)));
      crop_precision.push_back(human.size() ? hits / static_cast<double>(human.size()) : NAN);
      crop_recall.push_back(truth ? hits / static_cast<double>(truth) : NAN);
    }
    if (c.output.human_pcd) {
      pcd("human/" + stem + ".pcd", human);
    }
    if (c.output.kitti_bin) {
      dataset::write_kitti_bin(dir / "kitti" / (stem + ".bin"), cloud);
      written("kitti/" + stem + ".bin");
    }
    if (c.output.range_exr) {
      dataset::RangeImageRecord rec{
          range_image.rows, range_image.cols, range_image.range, range_image.intensity,
          std::vector<float>(range_image.semantic.begin(), range_image.semantic.end())};
      if (dropped[static_cast<size_t>(f)]) std::fill(rec.range.begin(), rec.range.end(), 0.0f);
      dataset::write_range_exr(dir / "range" / (stem + ".exr"), rec);
      written("range/" + stem + ".exr");
    }

    // The rig's scans over the same interval, each in its own sensor frame, dropped with the primary's.
    lap.to(tm_.write);
    for (auto& r : rig) {
      double rig_world_s = 0, rig_occlusion_s = 0;
      const auto rig_pose = [&](double) { return r->world_from_sensor; };
      r->meter.begin(*world, t0);
      o.after_slice = [&](const sensors::SliceRays& rays) {
        Lap m;
        r->meter.add(*world, rays);
        m.to(rig_occlusion_s);
      };
      const sensors::PointFrame& rf = r->sweep.run(
          world->full(),
          [&](const sensors::Slice& slice, sensors::RayCaster&) {
            Lap w;
            world->pose(slice);
            w.to(rig_world_s);
          },
          rig_pose, o);
      r->occlusion.push_back(r->meter.finish().ratio);
      dataset::PointCloud rc = dropped[static_cast<size_t>(f)] ? dataset::PointCloud{} : to_cloud(rf);
      lap.to(tm_.cast);
      tm_.cast -= rig_world_s + rig_occlusion_s;
      tm_.world += rig_world_s;
      tm_.occlusion += rig_occlusion_s;
      const dataset::PointCloud rh = rc.select(dataset::Label::kHuman);
      const std::string base = "sensors/" + r->name + "/";
      if (c.output.frame_pcd) {
        pcd(base + "frames/" + stem + ".pcd", rc);
      }
      if (c.output.human_pcd) {
        pcd(base + "human/" + stem + ".pcd", rh);
      }
      r->points.push_back(static_cast<int64_t>(rc.size()));
      r->human_points.push_back(static_cast<int64_t>(rh.size()));
      lap.to(tm_.write);
    }

    // Ground truth at the sweep's mean firing time, in the world and in the sensor frame.
    const bodies::Joints jw = world->joints_world(tm);
    if (c.scene.subject.drive == "physics")
      tracking.push_back((jw - world->target_joints_world(tm)).rowwise().norm().mean());
    const Eigen::Isometry3d sensor_from_world = layout.world_from_sensor.inverse();
    for (int k = 0; k < bodies::kNumJoints; ++k) {
      const Eigen::Vector3d pw = jw.row(k).transpose(), ps = sensor_from_world * pw;
      for (int d = 0; d < 3; ++d) {
        joints_world.push_back(pw[d]);
        joints.push_back(ps[d]);
      }
    }
    for (size_t k = 0; k < world->pedestrian_count(); ++k) {
      const bodies::Joints j = world->pedestrian_joints_world(k, tm);
      for (int r = 0; r < bodies::kNumJoints; ++r)
        for (int d = 0; d < 3; ++d) walker_joints.push_back(j(r, d));
    }
    const bodies::Pose p = world->pose_at(tm);
    poses.insert(poses.end(), p.data(), p.data() + p.size());
    const Eigen::Vector3d tr = world->trans_at(tm);
    trans.insert(trans.end(), tr.data(), tr.data() + 3);
    times.push_back(t0);
    occlusion.push_back(occ.ratio);
    visibility.insert(visibility.end(), occ.part_visibility.begin(), occ.part_visibility.end());
    points.push_back(static_cast<int64_t>(cloud.size()));
    human_points.push_back(static_cast<int64_t>(human.size()));
    lap.to(tm_.write);
  }

  // Motion and labels of the sequence in the SMPL/AMASS convention plus our keys.
  const size_t T = static_cast<size_t>(frames);
  std::vector<double> beta(layout.beta.data(), layout.beta.data() + layout.beta.size());
  npy::Archive motion_npz = {
      {"poses", npy::Array::from_double({T, 72}, poses)},
      {"trans", npy::Array::from_double({T, 3}, trans)},
      {"betas", npy::Array::from_double({beta.size()}, beta)},
      {"joints", npy::Array::from_double({T, 24, 3}, joints)},
      {"joints_world", npy::Array::from_double({T, 24, 3}, joints_world)},
      {"timestamps", npy::Array::from_double({T}, times)},
      {"fps", npy::Array::from_double({}, {1.0 / period})},
      {"occlusion", npy::Array::from_double({T}, occlusion)},
      {"part_visibility", npy::Array::from_double({T, 24}, visibility)},
      {"dropped", npy::Array::from_int64({T}, std::vector<int64_t>(dropped.begin(), dropped.end()))},
      {"points", npy::Array::from_int64({T}, points)},
      {"human_points", npy::Array::from_int64({T}, human_points)},
      {"world_from_sensor", npy::Array::from_double({4, 4}, matrix_values(layout.world_from_sensor))},
      {"world_from_body", npy::Array::from_double({4, 4}, matrix_values(layout.world_from_body))},
  };
  if (!c.scene.occlusion.schedule.empty()) {
    std::vector<double> per_frame;
    for (int f = 0; f < frames; ++f) per_frame.push_back(pieces[piece_of(f * period)].target);
    motion_npz["occlusion_target"] = npy::Array::from_double({T}, per_frame);
  }
  if (!tracking.empty()) motion_npz["tracking_error_m"] = npy::Array::from_double({T}, tracking);
  if (world->pedestrian_count() > 0)
    motion_npz["pedestrian_joints_world"] =
        npy::Array::from_double({T, world->pedestrian_count(), 24, 3}, walker_joints);
  for (const auto& r : rig) {
    const std::string key = "rig_" + r->name + "_";
    motion_npz[key + "world_from_sensor"] = npy::Array::from_double({4, 4}, matrix_values(r->world_from_sensor));
    motion_npz[key + "occlusion"] = npy::Array::from_double({T}, r->occlusion);
    motion_npz[key + "points"] = npy::Array::from_int64({T}, r->points);
    motion_npz[key + "human_points"] = npy::Array::from_int64({T}, r->human_points);
  }
  if (segmenter) {
    motion_npz["crop_precision"] = npy::Array::from_double({T}, crop_precision);
    motion_npz["crop_recall"] = npy::Array::from_double({T}, crop_recall);
  }
  npy::save_npz(dir / "motion.npz", motion_npz);
  written("motion.npz");

  // sequence.json, written last, marks the sequence done and holds its checksums.
  double mean_occ = 0;
  for (double o : occlusion) mean_occ += o / static_cast<double>(T);
  json meta{{"index", index},
            {"frames", frames},
            {"fps", 1.0 / period},
            {"sensor", model.name},
            {"crop", c.crop.method},
            {"occlusion_mean", mean_occ},
            {"occlusion_target", c.scene.occlusion.target},
            {"occlusion_mode", c.scene.occlusion.mode},
            {c.scene.occlusion.mode == "passing" ? "passing_width_m"
             : c.scene.occlusion.mode == "joints" ? "joints_panel_m"
                                                  : "wall_height_m",
             wall},
            {"subject_distance_m", layout.subject_distance_m},
            {"pedestrians", layout.pedestrians.size()},
            {"files", json::array()}};
  if (!c.scene.occlusion.schedule.empty()) {
    meta["occlusion_schedule"] = json::array();
    for (const auto& p : pieces)
      meta["occlusion_schedule"].push_back({{"from_s", std::isfinite(p.from) ? p.from : 0.0},
                                            {"target", p.target},
                                            {"probed_mean", p.best_mean},
                                            {"size_m", p.best}});
  }
  if (!rig.empty()) {
    meta["rig"] = json::array();
    for (const auto& r : rig) {
      double mean = 0;
      for (double v : r->occlusion) mean += v / static_cast<double>(T);
      meta["rig"].push_back({{"name", r->name}, {"sensor", r->model.name}, {"occlusion_mean", mean}});
    }
  }
  for (const auto& [path, record] : files)
    meta["files"].push_back({{"path", path}, {"sha256", record.sha256}, {"bytes", record.bytes}});
  write_file_atomic(dir / "sequence.json", meta.dump(1) + "\n");
  lap.to(tm_.write);
  return frames;
}

namespace {

// True when dir/sequence.json exists and every file it lists matches its checksum.
bool sequence_done(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "sequence.json", ec)) return false;
  try {
    const json meta = json::parse(read_file(dir / "sequence.json"));
    for (const auto& f : meta.at("files")) {
      const fs::path p = dir / f.at("path").get<std::string>();
      if (!fs::is_regular_file(p, ec) || fs::file_size(p) != f.at("bytes").get<uint64_t>() ||
          sha256_file(p) != f.at("sha256").get<std::string>())
        return false;
    }
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

GenerateSummary generate(const GeneratorConfig& c, const GenerateOptions& o) {
  validate_generator_config(c);
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw InputError("--shard: expected i/N with 0 <= i < N");
  const bool shared_dir = o.resume || o.force || o.shard_count > 1;
  OutputDir out(o.out, shared_dir ? ExistingOutput::kResume : ExistingOutput::kRefuse);
  if (!o.resolved_config_yaml.empty()) {
    // A directory holds one dataset: a different config there is refused.
    const fs::path rc = o.out / "resolved_config.yaml";
    std::error_code ec;
    if (fs::exists(rc, ec) && read_file(rc) != o.resolved_config_yaml && !o.force)
      throw InputError(rc.string() +
                       ": the output directory holds a dataset of another config (use --force)");
    write_file_atomic(rc, o.resolved_config_yaml);
  }

  std::vector<uint64_t> todo;
  GenerateSummary summary;
  // Sequences whose files this run has checked or written; the others are checked for the manifest.
  std::vector<bool> known(static_cast<size_t>(c.dataset.sequences), false);
  for (int i = o.shard_index; i < c.dataset.sequences; i += o.shard_count) {
    const fs::path dir = o.out / sequence_name(static_cast<uint64_t>(i));
    if ((o.resume || o.shard_count > 1) && sequence_done(dir)) {
      ++summary.skipped;
      known[static_cast<size_t>(i)] = true;
      continue;
    }
    todo.push_back(static_cast<uint64_t>(i));
  }

  Progress progress("generate", todo.size() * static_cast<uint64_t>(c.dataset.frames), "frames");
  std::mutex mu;
  tbb::task_arena arena(std::max(1, o.workers));
  arena.execute([&] {
    tbb::parallel_for(size_t{0}, todo.size(), [&](size_t k) {
      const fs::path dir = o.out / sequence_name(todo[k]);
      std::error_code ec;
      fs::remove_all(dir, ec);  // an unfinished sequence is redone from scratch
      GenerateTimings t;
      int frames = 0;
      try {
        frames = generate_sequence(c, todo[k], dir, &t);
      } catch (...) {
        fs::remove_all(dir, ec);  // a failed sequence (disk full, ...) leaves nothing behind
        throw;
      }
      progress.advance(static_cast<uint64_t>(frames));
      std::lock_guard lock(mu);
      out.keep();  // finished sequences stay for --resume, whatever fails later
      ++summary.generated;
      known[todo[k]] = true;
      summary.frames += frames;
      summary.timings += t;
    });
  });
  progress.finish();
  out.keep();

  // manifest.json, last: only when every sequence of the dataset is done.
  Manifest manifest;
  for (int i = 0; i < c.dataset.sequences; ++i) {
    const std::string name = sequence_name(static_cast<uint64_t>(i));
    if (!known[static_cast<size_t>(i)] && !sequence_done(o.out / name)) return summary;
    const json meta = json::parse(read_file(o.out / name / "sequence.json"));
    for (const auto& f : meta.at("files"))
      manifest.files.push_back({name + "/" + f.at("path").get<std::string>(),
                                f.at("sha256").get<std::string>(), f.at("bytes").get<uint64_t>()});
    manifest.add_file(o.out, name + "/sequence.json");
  }
  if (!o.resolved_config_yaml.empty()) manifest.add_file(o.out, "resolved_config.yaml");
  json splits{{"train", json::array()}, {"val", json::array()}};
  for (int i = 0; i < c.dataset.sequences; ++i) {
    const double u = Stream(c.dataset.seed, static_cast<uint64_t>(i), "dataset/split").uniform();
    splits[u < c.dataset.val_fraction ? "val" : "train"].push_back(sequence_name(static_cast<uint64_t>(i)));
  }
  manifest.metadata_json = json{
      {"format", "bmlicap-dataset"},
      {"format_version", 1},
      {"seed", c.dataset.seed},
      {"sequences", c.dataset.sequences},
      {"frames_per_sequence", c.dataset.frames},
      {"splits", splits},
      {"tool",
       "bmlicap 0.1.0"}}.dump();
  manifest.write(o.out);
  summary.complete = true;
  return summary;
}

}  // namespace bml::sim
