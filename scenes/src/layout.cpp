#include "bml/scenes/layout.hpp"

#include <bml/bodies/frames.hpp>
#include <bml/bodies/shape_space.hpp>
#include <bml/core/rng.hpp>
#include <bml/scenes/mesh_asset.hpp>
#include <algorithm>
#include <cmath>

namespace bml::scenes {
namespace {

Eigen::Isometry3d yaw_at(const Eigen::Vector3d& p, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(p);
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

constexpr double kDeg = M_PI / 180.0;
// Random walks of the procedural library stay within this radius of their start.
constexpr double kSubjectArea = 4.0;

}  // namespace

Layout sample_layout(const SceneSpec& scene, const sensors::SensorSpec& sensor, uint64_t seed,
                     uint64_t sequence) {
  Stream rng(seed, sequence, "scene/layout");
  Layout l;
  l.terrain = Terrain::sample(scene.ground, seed, sequence);
  const Terrain& ground = l.terrain;

  // Subject: distance, azimuth from the sensor, heading, shape.
  l.subject_distance_m = rng.uniform(scene.subject.min_distance_m, scene.subject.max_distance_m);
  l.subject_azimuth_rad = rng.uniform(-M_PI, M_PI);
  const double heading = rng.uniform(-M_PI, M_PI);
  const Eigen::Vector3d start(l.subject_distance_m * std::cos(l.subject_azimuth_rad),
                              l.subject_distance_m * std::sin(l.subject_azimuth_rad), 0.0);
  l.world_from_body = yaw_at(start, heading) * bodies::body_to_world();
  Stream shape = rng.child("shape");
  l.beta = scene.subject.random_shape ? bodies::sample_beta(shape) : Eigen::VectorXd::Zero(10);
  // Materials: the configured reflectivity per part, jittered per sequence.
  Stream materials = rng.child("materials");
  const auto& parts = scene.subject.part_reflectivity;
  for (size_t p = 0; p < 24; ++p) {
    const double base = parts.size() == 24 ? parts[p] : scene.subject.reflectivity;
    const double jitter = scene.subject.reflectivity_jitter;
    l.part_reflectivity.push_back(
        jitter > 0 ? std::clamp(base + materials.uniform(-jitter, jitter), 0.0, 1.0) : base);
  }

  // Sensor: configured mount with a random height and a tilt towards the subject.
  const double height = rng.uniform(scene.mount.min_height_m, scene.mount.max_height_m);
  const double tilt = rng.uniform(0.0, scene.mount.max_tilt_deg) * kDeg;
  const Eigen::Vector3d rpy(sensor.rpy_deg.size() == 3 ? sensor.rpy_deg[0] * kDeg : 0.0,
                            sensor.rpy_deg.size() == 3 ? sensor.rpy_deg[1] * kDeg : 0.0,
                            sensor.rpy_deg.size() == 3 ? sensor.rpy_deg[2] * kDeg : 0.0);
  const Eigen::Vector2d mount(sensor.position_m.size() == 3 ? sensor.position_m[0] : 0.0,
                              sensor.position_m.size() == 3 ? sensor.position_m[1] : 0.0);
  l.world_from_sensor = Eigen::Isometry3d::Identity();
  l.world_from_sensor.translate(Eigen::Vector3d(mount.x(), mount.y(), ground.height(mount.x(), mount.y()) + height));
  l.world_from_sensor.rotate(Eigen::AngleAxisd(rpy.z() + l.subject_azimuth_rad, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rpy.y() + tilt, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()));

  // Explicit occluders, then random clutter kept off the subject's area.
  for (size_t i = 0; i < scene.occluders.size(); ++i) {
    const auto& o = scene.occluders[i];
    Occluder b;
    b.name = o.kind + "_" + std::to_string(i);
    b.size = Eigen::Vector3d(o.size_m[0], o.size_m[1], o.size_m[2]);
    if (o.kind == "mesh") {
      b.mesh = load_mesh_asset({o.mesh_file.resolved, o.scale, o.up_axis});
      Eigen::AlignedBox3f box;
      for (size_t k = 0; k < b.mesh->vertex_count(); ++k) box.extend(Eigen::Vector3f::Map(&b.mesh->vertices[3 * k]));
      b.size = box.sizes().cast<double>();
    }
    const Eigen::Vector2d xy(o.position_m[0], o.position_m[1]);
    const double floor = ground.floor_under(xy, b.size.head<2>() / 2, o.yaw_deg * kDeg);
    b.world_from_base = yaw_at(Eigen::Vector3d(xy.x(), xy.y(), floor + o.position_m[2]), o.yaw_deg * kDeg);
    b.reflectivity = o.reflectivity;
    b.dynamic = o.dynamic;
    for (size_t k = 0; k + 1 < o.path_m.size(); k += 2) b.path.emplace_back(o.path_m[k], o.path_m[k + 1]);
    b.speed = o.speed_mps;
    if (b.kinematic()) b.world_from_base = b.pose_at(0.0, ground);
    l.occluders.push_back(b);
  }
  Stream clutter = rng.child("clutter");
  const double keep_out = kSubjectArea + scene.clutter.keep_out_m;
  for (int i = 0, tries = 0; i < scene.clutter.count && tries < 100 * (scene.clutter.count + 1); ++tries) {
    const double r = clutter.uniform(scene.clutter.min_radius_m, scene.clutter.max_radius_m);
    const double a = clutter.uniform(-M_PI, M_PI);
    const Eigen::Vector3d p(r * std::cos(a), r * std::sin(a), 0.0);
    const Eigen::Vector3d size(clutter.uniform(scene.clutter.min_size_m, scene.clutter.max_size_m),
                               clutter.uniform(scene.clutter.min_size_m, scene.clutter.max_size_m),
                               clutter.uniform(scene.clutter.min_size_m, scene.clutter.max_size_m));
    const double yaw = clutter.uniform(-M_PI, M_PI);
    const bool dynamic = clutter.uniform() < scene.clutter.dynamic_fraction;
    const double reflectivity = clutter.uniform(0.1, 0.8);
    if ((p - start).head<2>().norm() < keep_out + size.head<2>().norm() / 2) continue;
    Occluder b;
    b.name = "clutter_" + std::to_string(i);
    b.size = size;
    // Dynamic boxes start in the air and fall under MuJoCo physics.
    const double floor = ground.floor_under(p.head<2>(), size.head<2>() / 2, yaw);
    b.world_from_base = yaw_at(p + Eigen::Vector3d(0, 0, floor + (dynamic ? 0.5 + size.z() : 0.0)), yaw);
    b.reflectivity = reflectivity;
    b.dynamic = dynamic;
    l.occluders.push_back(b);
    ++i;
  }

  // Pedestrians: started around the sensor, headed so that their line misses the subject's area.
  Stream walkers = rng.child("pedestrians");
  const auto& ps = scene.pedestrians;
  const double clear = kSubjectArea + ps.keep_out_m;
  for (int i = 0, tries = 0; i < ps.count && tries < 100 * (ps.count + 1); ++tries) {
    const double r = walkers.uniform(ps.min_radius_m, ps.max_radius_m);
    const double a = walkers.uniform(-M_PI, M_PI);
    const double yaw = walkers.uniform(-M_PI, M_PI);
    Stream shape_k = walkers.child("shape/" + std::to_string(tries));
    const double offset = walkers.uniform(0.0, 5.0);
    const Eigen::Vector2d p(r * std::cos(a), r * std::sin(a));
    // Its heading line's closest approach to the subject's start (its own start when behind it).
    const Eigen::Vector2d to = start.head<2>() - p, d(std::cos(yaw), std::sin(yaw));
    const double along = std::max(0.0, to.dot(d));
    if ((to - along * d).norm() < clear + (ps.path == "random_walk" ? kSubjectArea : 0.0)) continue;
    Pedestrian w;
    w.name = "pedestrian_" + std::to_string(i);
    // body_to_world() turns the body's forward (+Z) into world +X; the yaw then heads it along d.
    w.world_from_body = yaw_at(Eigen::Vector3d(p.x(), p.y(), 0.0), yaw) * bodies::body_to_world();
    w.beta = ps.random_shape ? bodies::sample_beta(shape_k) : Eigen::VectorXd::Zero(10);
    w.reflectivity = ps.reflectivity;
    w.time_offset_s = offset;
    l.pedestrians.push_back(w);
    ++i;
  }
  return l;
}

Eigen::Isometry3d Occluder::pose_at(double t, const Terrain& terrain) const {
  if (!kinematic()) return world_from_base;
  if (!track.empty()) {
    // Linear between the samples around t (positions; rotations slerped).
    const auto after = std::lower_bound(track.begin(), track.end(), t,
                                        [](const auto& s, double time) { return s.first < time; });
    if (after == track.begin()) return track.front().second;
    if (after == track.end()) return track.back().second;
    const auto& [t0, a] = *(after - 1);
    const auto& [t1, b] = *after;
    const double w = t1 > t0 ? (t - t0) / (t1 - t0) : 1.0;
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.translate((1 - w) * a.translation() + w * b.translation());
    p.rotate(Eigen::Quaterniond(a.rotation()).slerp(w, Eigen::Quaterniond(b.rotation())));
    return p;
  }
  double length = 0;
  for (size_t k = 0; k + 1 < path.size(); ++k) length += (path[k + 1] - path[k]).norm();
  // Arc length travelled, folded back and forth over the path.
  double s = length > 0 ? std::fmod(std::max(0.0, speed * t), 2 * length) : 0.0;
  const bool back = s > length;
  if (back) s = 2 * length - s;
  size_t k = 0;
  while (k + 2 < path.size() && s > (path[k + 1] - path[k]).norm()) s -= (path[k + 1] - path[k]).norm(), ++k;
  const Eigen::Vector2d d = path[k + 1] - path[k];
  const double n = d.norm();
  const Eigen::Vector2d p = n > 0 ? Eigen::Vector2d(path[k] + d * std::min(1.0, s / n)) : path[k];
  const double yaw = std::atan2(d.y(), d.x()) + (back ? M_PI : 0.0);
  return yaw_at(Eigen::Vector3d(p.x(), p.y(), terrain.floor_under(p, size.head<2>() / 2, yaw)), yaw);
}

Occluder occluder_wall(const SceneSpec& scene, const Layout& layout, double height_m) {
  const Eigen::Vector3d sensor = layout.world_from_sensor.translation();
  const Eigen::Vector3d subject = layout.world_from_body.translation();
  Eigen::Vector3d dir = subject - sensor;
  dir.z() = 0;
  const double dist = dir.norm();
  dir /= std::max(dist, 1e-9);
  // The wall stands a third of the way from the subject to the sensor, across the line of sight.
  const double along = std::max(0.5, dist / 3.0);
  const double width = 2.0 * kSubjectArea + 2.0;
  Eigen::Vector3d centre = subject - along * dir;
  const double yaw = std::atan2(dir.y(), dir.x());
  centre.z() = layout.terrain.floor_under(centre.head<2>(), Eigen::Vector2d(0.1, width / 2), yaw);
  Occluder b;
  b.name = "occlusion_wall";
  b.controlled = true;
  b.reflectivity = 0.35;
  b.size = Eigen::Vector3d(0.2, width, std::max(height_m, 0.01));
  b.world_from_base = yaw_at(centre, yaw);
  return b;
}

Occluder occluder_passing(const SceneSpec&, const Layout& layout, double width_m) {
  const Eigen::Vector3d sensor = layout.world_from_sensor.translation();
  const Eigen::Vector3d subject = layout.world_from_body.translation();
  Eigen::Vector2d dir = (subject - sensor).head<2>();
  const double dist = dir.norm();
  dir /= std::max(dist, 1e-9);
  const Eigen::Vector2d across(-dir.y(), dir.x());
  const Eigen::Vector2d centre = subject.head<2>() - std::max(0.5, dist / 3.0) * dir;
  const double reach = kSubjectArea + 2.0 + width_m / 2;
  Occluder b;
  b.name = "occlusion_passing";
  b.controlled = true;
  b.reflectivity = 0.35;
  // Its long side lies along the path: the panel's width crosses the line of sight.
  b.size = Eigen::Vector3d(std::max(width_m, 0.01), 0.3, 1.9);
  // It enters the line of sight at once, crosses it, and sweeps the area back and forth.
  b.path = {centre - (width_m / 2 + 0.5) * across, centre + reach * across, centre - reach * across};
  b.speed = 1.5;
  b.world_from_base = b.pose_at(0.0, layout.terrain);
  return b;
}

Occluder occluder_over_joints(const Layout& layout, double side_m,
                              const std::vector<std::pair<double, Eigen::Vector3d>>& targets) {
  const Eigen::Vector3d sensor = layout.world_from_sensor.translation();
  Occluder b;
  b.name = "occlusion_joints";
  b.controlled = true;
  b.reflectivity = 0.35;
  b.size = Eigen::Vector3d(0.05, std::max(side_m, 0.01), std::max(side_m, 0.01));
  for (const auto& [t, target] : targets) {
    // Thin along the line of sight, its centre on it; the base frame is the bottom face's centre.
    const Eigen::Vector3d centre = target + (sensor - target) / 3.0;
    const Eigen::Vector3d d = target - sensor;
    b.track.emplace_back(t, yaw_at(centre - Eigen::Vector3d(0, 0, b.size.z() / 2), std::atan2(d.y(), d.x())));
  }
  b.world_from_base = targets.empty() ? Eigen::Isometry3d::Identity() : b.track.front().second;
  return b;
}

Occluder controlled_occluder(const SceneSpec& scene, const Layout& layout, double size,
                             const std::vector<std::pair<double, Eigen::Vector3d>>& targets) {
  if (scene.occlusion.mode == "joints") return occluder_over_joints(layout, size, targets);
  return scene.occlusion.mode == "passing" ? occluder_passing(scene, layout, size)
                                           : occluder_wall(scene, layout, size);
}

double controlled_size_limit(const SceneSpec& scene) {
  if (scene.occlusion.mode == "joints") return 1.5;
  return scene.occlusion.mode == "passing" ? 2.0 * (kSubjectArea + 2.0) : 2.4;
}

}  // namespace bml::scenes
