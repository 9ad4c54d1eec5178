#include "bml/sim/occlusion_meter.hpp"

#include <algorithm>
#include <cmath>

namespace bml::sim {
namespace {

// Whether the ray o + s d, s >= 0, meets the box (slab test; a zero direction component keeps
// the ray in or out of that slab).
bool meets(const Eigen::AlignedBox3f& box, const Eigen::Vector3f& o, const Eigen::Vector3f& d) {
  float near = 0.0f, far = INFINITY;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12f) {
      if (o[a] < box.min()[a] || o[a] > box.max()[a]) return false;
      continue;
    }
    float s0 = (box.min()[a] - o[a]) / d[a], s1 = (box.max()[a] - o[a]) / d[a];
    if (s0 > s1) std::swap(s0, s1);
    near = std::max(near, s0);
    far = std::min(far, s1);
    if (near > far) return false;
  }
  return true;
}

void push_ray(sensors::RayBatch& b, const Eigen::Vector3f& o, const Eigen::Vector3f& d) {
  b.ox.push_back(o.x());
  b.oy.push_back(o.y());
  b.oz.push_back(o.z());
  b.dx.push_back(d.x());
  b.dy.push_back(d.y());
  b.dz.push_back(d.z());
  b.t.push_back(0.0);
  b.beam.push_back(0);
  b.column.push_back(0);
}

void clear_rays(sensors::RayBatch& b) {
  for (auto* v : {&b.ox, &b.oy, &b.oz, &b.dx, &b.dy, &b.dz}) v->clear();
  b.t.clear();
  b.beam.clear();
  b.column.clear();
}

bool is_subject(const sensors::HitLabels& l) {
  return l.semantic == sensors::SemanticClass::Human;
}

}  // namespace

OcclusionMeter::OcclusionMeter(const sensors::FiringSchedule& schedule, int slices)
    : sweep_(schedule, nullptr), slices_(slices), period_s_(schedule.frame_period_s()) {}

void OcclusionMeter::begin(World& world, double start_time_s) {
  with_.fill(0);
  without_.fill(0);
  visible_ = unoccluded_ = 0;
  // Only rays that meet the box holding the subject over the frame can count (1 cm of slack).
  const Eigen::AlignedBox3d b = world.subject_bounds(start_time_s, start_time_s + period_s_);
  region_ = b.isEmpty() ? Eigen::AlignedBox3f()
                        : Eigen::AlignedBox3f(b.min().cast<float>() - Eigen::Vector3f::Constant(0.01f),
                                              b.max().cast<float>() + Eigen::Vector3f::Constant(0.01f));
}

void OcclusionMeter::add(World& world, const sensors::SliceRays& s) {
  if (region_.isEmpty()) return;
  const sensors::RayBatch& local = s.local;
  // The slice's clean world rays (as the sweep makes them without noise) that can meet the subject.
  clear_rays(rays_);
  uint32_t column = ~0u;
  Eigen::Matrix3f rot = Eigen::Matrix3f::Identity();
  Eigen::Vector3f shift = Eigen::Vector3f::Zero();
  for (size_t i = s.begin; i < s.end; ++i) {
    if (local.column[i] != column) {
      column = local.column[i];
      const Eigen::Isometry3d& pose = s.column_pose[column - static_cast<uint32_t>(s.slice.first_column)];
      rot = pose.linear().cast<float>();
      shift = pose.translation().cast<float>();
    }
    const Eigen::Vector3f org = rot * Eigen::Vector3f(local.ox[i], local.oy[i], local.oz[i]) + shift;
    const Eigen::Vector3f dir = rot * Eigen::Vector3f(local.dx[i], local.dy[i], local.dz[i]);
    if (meets(region_, org, dir)) push_ray(rays_, org, dir);
  }
  if (rays_.size() == 0) return;
  world.full().cast(rays_, hits_);
  // Subject hits count with and without occluders; rays stopped by anything else go again.
  clear_rays(blocked_);
  for (size_t k = 0; k < rays_.size(); ++k) {
    if (!hits_[k].hit()) continue;
    const sensors::HitLabels l = world.full().labels(hits_[k]);
    if (is_subject(l)) {
      ++visible_;
      ++unoccluded_;
      if (l.body_part >= 0 && l.body_part < 24) ++with_[l.body_part], ++without_[l.body_part];
    } else {
      push_ray(blocked_, Eigen::Vector3f(rays_.ox[k], rays_.oy[k], rays_.oz[k]),
               Eigen::Vector3f(rays_.dx[k], rays_.dy[k], rays_.dz[k]));
    }
  }
  if (blocked_.size() == 0) return;
  world.full().cast_only(world.subject_geometry(), blocked_, hits_);
  for (size_t k = 0; k < blocked_.size(); ++k) {
    if (!hits_[k].hit()) continue;
    const sensors::HitLabels l = world.full().labels(hits_[k]);
    if (!is_subject(l)) continue;
    ++unoccluded_;
    if (l.body_part >= 0 && l.body_part < 24) ++without_[l.body_part];
  }
}

OcclusionSample OcclusionMeter::finish() const {
  OcclusionSample s;
  s.visible = visible_;
  s.unoccluded = unoccluded_;
  s.ratio = s.unoccluded > 0 ? 1.0 - static_cast<double>(std::min(s.visible, s.unoccluded)) / s.unoccluded : 0.0;
  for (int p = 0; p < 24; ++p)
    s.part_visibility[p] = without_[p] > 0 ? std::min(1.0, static_cast<double>(with_[p]) / without_[p]) : -1.0;
  return s;
}

OcclusionSample OcclusionMeter::measure(World& world, const sensors::SensorPoseAtTime& pose, uint64_t frame,
                                        double start_time_s) {
  begin(world, start_time_s);
  sensors::SweepOptions o;
  o.slices = slices_ > 0 ? slices_ : 1;
  o.per_column = slices_ == 0;
  o.frame = frame;
  o.start_time_s = start_time_s;
  o.cast = false;
  o.region = world.subject_bounds(start_time_s, start_time_s + period_s_);
  o.after_slice = [&](const sensors::SliceRays& s) { add(world, s); };
  sweep_.run(world.full(), [&](const sensors::Slice& slice, sensors::RayCaster&) { world.pose(slice); }, pose, o);
  return finish();
}

}  // namespace bml::sim
