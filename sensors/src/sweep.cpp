#include "bml/sensors/sweep.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bml/core/error.hpp>
#include <cmath>

namespace bml::sensors {
namespace {

// One return of one ray, computed in parallel and appended in ray order.
struct Pending {
  bool kept = false;
  uint8_t return_index = 0;
  float x, y, z, intensity, reflectivity, range, clean_range, cos_incidence;
  HitLabels labels;
  GeometryId geometry;
  uint32_t primitive;
  float u, v;
};

}  // namespace

struct Sweep::Impl {
  const FiringSchedule& schedule;
  const NoiseModel* noise;
  RayBatch world;  // world-frame rays of one slice, in packet order
  std::vector<Hit> hits;
  PacketLayout layout;  // grid index (ray k, sub-ray s) -> position in world and hits
  std::vector<Pending> pending;
  std::vector<Eigen::Matrix3f> rotation;  // world-from-sensor per column of the slice
  std::vector<Eigen::Vector3f> translation;
  PointFrame frame;
  size_t subs = 1;
  int max_returns = 1;

  Impl(const FiringSchedule& s, const NoiseModel* n) : schedule(s), noise(n) {
    if (noise && noise->footprint_enabled()) subs = noise->footprint(0).size();
    if (noise) max_returns = noise->max_returns();
  }

  // Column poses of a slice in float, once per column.
  void set_column_poses(const std::vector<Eigen::Isometry3d>& column_pose) {
    rotation.resize(column_pose.size());
    translation.resize(column_pose.size());
    for (size_t c = 0; c < column_pose.size(); ++c) {
      rotation[c] = column_pose[c].linear().cast<float>();
      translation[c] = column_pose[c].translation().cast<float>();
    }
  }

  // R v spelled out: Eigen's 3x3 product is an out-of-line call at -O2, once per ray.
  static Eigen::Vector3f rotate(const Eigen::Matrix3f& r, const Eigen::Vector3f& v) {
    return {r(0, 0) * v.x() + r(0, 1) * v.y() + r(0, 2) * v.z(), r(1, 0) * v.x() + r(1, 1) * v.y() + r(1, 2) * v.z(),
            r(2, 0) * v.x() + r(2, 1) * v.y() + r(2, 2) * v.z()};
  }

  void store_world_ray(size_t j, const Eigen::Vector3f& org, const Eigen::Vector3f& dir) {
    world.ox[j] = org.x();
    world.oy[j] = org.y();
    world.oz[j] = org.z();
    world.dx[j] = dir.x();
    world.dy[j] = dir.y();
    world.dz[j] = dir.z();
  }

  // World rays of local rays r0 + [k0, k1) into world[k0 * subs, k1 * subs), with jitter and
  // footprint sub-rays.
  void make_world_rays(const RayBatch& local, size_t r0, size_t k0, size_t k1, int c0,
                       const NoiseDraws* draws) {
    const size_t nb = schedule.beams();
    for (size_t k = k0; k != k1; ++k) {
      const size_t i = r0 + k;
      const size_t c = local.column[i] - c0;
      const Eigen::Matrix3f& rot = rotation[c];
      const Eigen::Vector3f org =
          rotate(rot, Eigen::Vector3f(local.ox[i], local.oy[i], local.oz[i])) + translation[c];
      Eigen::Vector3f d(local.dx[i], local.dy[i], local.dz[i]);
      if (noise) d = noise->jitter(d, *draws, i);
      const uint32_t* at = &layout.position[k * subs];
      if (subs == 1) {
        store_world_ray(at[0], org, rotate(rot, d));
        continue;
      }
      // Footprint sub-rays span the divergence around the (jittered) direction.
      Eigen::Vector3f eh = Eigen::Vector3f::UnitZ().cross(d);
      eh = eh.squaredNorm() > 1e-12f ? eh.normalized() : Eigen::Vector3f::UnitY();
      const Eigen::Vector3f ev = d.cross(eh);
      const std::vector<FootprintSample>& fp = noise->footprint(static_cast<int>(i % nb));
      for (size_t s = 0; s < subs; ++s) {
        store_world_ray(at[s], org,
                        rot * (d + fp[s].offset_h * eh + fp[s].offset_v * ev).normalized());
      }
    }
  }

  // Sectors of the nominal rays of every slice, computed once per slice layout (and per frame
  // for non-repetitive patterns).
  struct Sector {
    double centre = 0.0, half_width = M_PI, max_elevation = M_PI / 2, max_origin = 0.0;
  };
  std::vector<Sector> sectors;
  std::vector<int> sector_bounds;
  uint64_t sector_frame = ~uint64_t{0};

  const std::vector<Sector>& slice_sectors(const RayBatch& local, const std::vector<int>& bounds,
                                           uint64_t frame) {
    const bool repetitive = schedule.model().pattern.kind == ScanPattern::Kind::Spinning;
    if (bounds == sector_bounds && (repetitive || frame == sector_frame)) return sectors;
    sector_bounds = bounds;
    sector_frame = frame;
    sectors.assign(bounds.size() - 1, Sector{});
    const size_t nb = schedule.beams();
    for (size_t k = 0; k + 1 < bounds.size(); ++k) {
      const size_t r0 = static_cast<size_t>(bounds[k]) * nb, r1 = static_cast<size_t>(bounds[k + 1]) * nb;
      Sector& sec = sectors[k];
      const double ref = std::atan2(local.dy[r0], local.dx[r0]);
      double lo = 0.0, hi = 0.0, elev = 0.0, origin = 0.0;
      for (size_t i = r0; i < r1; ++i) {
        const double a = std::remainder(std::atan2(local.dy[i], local.dx[i]) - ref, 2.0 * M_PI);
        lo = std::min(lo, a);
        hi = std::max(hi, a);
        elev = std::max(elev, std::abs(std::asin(std::clamp<double>(local.dz[i], -1.0, 1.0))));
        origin = std::max<double>(origin, Eigen::Vector3f(local.ox[i], local.oy[i], local.oz[i]).norm());
      }
      sec.centre = ref + 0.5 * (lo + hi);
      sec.half_width = hi - lo > M_PI ? M_PI : 0.5 * (hi - lo);
      sec.max_elevation = elev;
      sec.max_origin = origin;
    }
    return sectors;
  }

  // The reach test of slice k from its sector, the noise bound and the sensor's motion.
  Slice make_slice(const Sector& sec, double t, int c0, int c1, const Eigen::Isometry3d& mid,
                   const std::vector<Eigen::Isometry3d>& column_pose) const {
    Slice s;
    s.t = t;
    s.first_column = c0;
    s.end_column = c1;
    s.sensor_from_world = mid.inverse();
    double turn = 0.0, travel = 0.0;
    for (const auto& p : column_pose) {
      turn = std::max(turn, Eigen::AngleAxisd(mid.linear().transpose() * p.linear()).angle());
      travel = std::max(travel, (p.translation() - mid.translation()).norm());
    }
    const double err = (noise ? noise->max_direction_error_rad() : 0.0) + turn;
    const double c = std::cos(std::min(M_PI / 2, sec.max_elevation + err));
    s.azimuth_centre = sec.centre;
    s.azimuth_half_width = c < 0.05 || sec.half_width >= M_PI ? M_PI : sec.half_width + err / c + 1e-6;
    s.position_margin_m = travel + sec.max_origin * (1.0 + turn) + 1e-4;
    return s;
  }

  // Echoes of local ray i from its sub-ray hits, noise, and the reported point.
  void resolve(const RayCaster& caster, const RayBatch& local, size_t i, size_t k, const NoiseDraws* draws) {
    Pending* out = &pending[k * max_returns];
    for (int r = 0; r < max_returns; ++r) out[r].kept = false;
    const int beam = local.beam[i];
    const uint32_t* at = &layout.position[k * subs];
    const auto h = [&](size_t s) -> const Hit& { return hits[at[s]]; };
    if (subs == 1 && !h(0).hit()) return;
    thread_local std::vector<Echo> echoes;
    thread_local std::vector<SurfaceSample> samples;
    echoes.clear();
    samples.clear();
    HitLabels first_labels;
    for (size_t s = 0; s < subs; ++s) {
      if (!h(s).hit()) continue;
      const Eigen::Vector3f dw(world.dx[at[s]], world.dy[at[s]], world.dz[at[s]]);
      const float c = std::abs(h(s).normal.dot(dw));
      const HitLabels hl = caster.labels(h(s));
      if (s == 0) first_labels = hl;
      const float rho = hl.reflectivity;
      const float w = subs > 1 ? noise->footprint(beam)[s].weight : 1.0f;
      samples.push_back({h(s).distance, c, rho, w, static_cast<uint32_t>(s)});
    }
    if (samples.empty()) return;
    if (subs > 1) {
      echoes = noise->form_echoes(samples);
      noise->select_returns(echoes);
    } else {
      const SurfaceSample& s = samples[0];
      const double e = noise ? noise->intensity(s.reflectivity, s.cos_incidence, s.range_m)
                             : s.reflectivity * s.cos_incidence / std::max(1e-6f, s.range_m * s.range_m);
      echoes.push_back({s.range_m, e, s.cos_incidence, s.reflectivity, 0});
    }
    // Reported along the nominal beam from the beam origin, in the sensor frame.
    const Eigen::Vector3f o(local.ox[i], local.oy[i], local.oz[i]);
    const Eigen::Vector3f d(local.dx[i], local.dy[i], local.dz[i]);
    for (size_t r = 0; r < echoes.size() && static_cast<int>(r) < max_returns; ++r) {
      const Echo& e = echoes[r];
      NoisyReturn nr;
      if (noise) {
        nr = noise->apply(e, beam, *draws, i, static_cast<int>(r));
      } else {
        nr.kept = true;
        nr.range_m = nr.clean_range_m = e.range_m;
        nr.intensity = e.energy;
      }
      if (!nr.kept) continue;
      Pending& p = out[r];
      const Hit& hit = h(e.dominant_sub);
      const Eigen::Vector3f pt = o + static_cast<float>(nr.range_m) * d;
      p.kept = true;
      p.return_index = static_cast<uint8_t>(r);
      p.x = pt.x();
      p.y = pt.y();
      p.z = pt.z();
      p.intensity = static_cast<float>(nr.intensity);
      p.reflectivity = static_cast<float>(e.reflectivity);
      p.range = static_cast<float>(nr.range_m);
      p.clean_range = static_cast<float>(nr.clean_range_m);
      p.cos_incidence = static_cast<float>(e.cos_incidence);
      p.labels = e.dominant_sub == 0 && h(0).hit() ? first_labels : caster.labels(hit);
      p.geometry = hit.geometry;
      p.primitive = hit.primitive;
      p.u = hit.u;
      p.v = hit.v;
    }
  }

  void append(const RayBatch& local, size_t r0, size_t n) {
    for (size_t k = 0; k < n; ++k) {
      const size_t i = r0 + k;
      for (int r = 0; r < max_returns; ++r) {
        const Pending& p = pending[k * max_returns + r];
        if (!p.kept) continue;
        frame.x.push_back(p.x);
        frame.y.push_back(p.y);
        frame.z.push_back(p.z);
        frame.intensity.push_back(p.intensity);
        frame.reflectivity.push_back(p.reflectivity);
        frame.ring.push_back(static_cast<uint16_t>(schedule.model().beams[local.beam[i]].ring));
        frame.beam.push_back(local.beam[i]);
        frame.column.push_back(local.column[i]);
        frame.t.push_back(local.t[i]);
        frame.return_index.push_back(p.return_index);
        frame.range.push_back(p.range);
        frame.clean_range.push_back(p.clean_range);
        frame.cos_incidence.push_back(p.cos_incidence);
        frame.semantic.push_back(static_cast<uint8_t>(p.labels.semantic));
        frame.instance.push_back(p.labels.instance_id);
        frame.body_part.push_back(p.labels.body_part);
        frame.nearest_vertex.push_back(p.labels.nearest_vertex);
        frame.geometry.push_back(p.geometry);
        frame.primitive.push_back(p.primitive);
        frame.u.push_back(p.u);
        frame.v.push_back(p.v);
      }
    }
  }
};

Sweep::Sweep(const FiringSchedule& schedule, const NoiseModel* noise)
    : impl_(std::make_unique<Impl>(schedule, noise)) {}
Sweep::~Sweep() = default;

std::vector<int> Sweep::slice_columns(const SweepOptions& options) const {
  const int w = impl_->schedule.columns();
  const int k = options.per_column ? w : std::clamp(options.slices, 1, w);
  std::vector<int> bounds(k + 1);
  for (int s = 0; s <= k; ++s) bounds[s] = static_cast<int>(static_cast<int64_t>(s) * w / k);
  return bounds;
}

const PointFrame& Sweep::run(RayCaster& caster, const WorldAtTime& world, const SensorPoseAtTime& pose,
                             const SweepOptions& options) {
  Impl& m = *impl_;
  const FiringSchedule& sch = m.schedule;
  const RayBatch& local = sch.rays(options.frame);
  const size_t nb = sch.beams();
  m.frame.clear();
  m.frame.reserve(local.size() * m.max_returns);
  const NoiseDraws draws =
      m.noise ? m.noise->draws(options.frame) : NoiseDraws{Stream(0, 0, ""), Stream(0, 0, "")};
  m.frame.columns = sch.columns();
  m.frame.rings = static_cast<int>(nb);
  const std::vector<int> bounds = slice_columns(options);
  const auto& sectors = m.slice_sectors(local, bounds, options.frame);
  std::vector<Eigen::Isometry3d> column_pose;
  for (size_t k = 0; k + 1 < bounds.size(); ++k) {
    const int c0 = bounds[k], c1 = bounds[k + 1];
    // The world at the slice's mid time; the sensor at each column's time.
    const double t_mid = options.start_time_s + 0.5 * (sch.column_time(c0) + sch.column_time(c1 - 1));
    column_pose.resize(c1 - c0);
    for (int c = c0; c < c1; ++c) {
      column_pose[c - c0] =
          pose ? pose(options.start_time_s + sch.column_time(c)) : Eigen::Isometry3d::Identity();
    }
    const Eigen::Isometry3d mid = pose ? pose(t_mid) : Eigen::Isometry3d::Identity();
    const Slice slice = m.make_slice(sectors[k], t_mid, c0, c1, mid, column_pose);
    if (options.region && !slice.may_reach(*options.region)) continue;
    if (world) world(slice, caster);
    caster.commit();
    if (options.cull && !slice.may_reach(caster.bounds())) continue;

    const size_t r0 = static_cast<size_t>(c0) * nb, n = static_cast<size_t>(c1 - c0) * nb;
    if (!options.cast) {
      if (options.after_slice) options.after_slice(SliceRays{slice, local, r0, r0 + n, column_pose});
      continue;
    }
    // Rays, casts and echoes of the slice in one parallel pass, then appended in ray order.
    m.set_column_poses(column_pose);
    m.world.resize(n * m.subs);
    m.hits.resize(m.world.size());
    m.pending.resize(n * m.max_returns);
    // Tiles of the packet layout in parallel: rays, casts and echoes of each tile together.
    packet_layout(static_cast<size_t>(c1 - c0), nb, m.subs, m.layout);
    const size_t beam_chunks = (nb + 15) / 16;
    caster.parallel(m.layout.tiles(), 1, [&](size_t t0, size_t t1) {
      for (size_t t = t0; t != t1; ++t) {
        const size_t q0 = (t / beam_chunks) * 16, q1 = std::min<size_t>(c1 - c0, q0 + 16);
        const size_t b0 = (t % beam_chunks) * 16, b1 = std::min(nb, b0 + 16);
        for (size_t q = q0; q < q1; ++q) m.make_world_rays(local, r0, q * nb + b0, q * nb + b1, c0, &draws);
        caster.cast_serial(m.world, m.hits, m.layout.tile_begin[t], m.layout.tile_begin[t + 1]);
        for (size_t q = q0; q < q1; ++q) {
          for (size_t j = q * nb + b0; j < q * nb + b1; ++j) m.resolve(caster, local, r0 + j, j, &draws);
        }
      }
    });
    m.append(local, r0, n);
    if (options.after_slice) options.after_slice(SliceRays{slice, local, r0, r0 + n, column_pose});
  }
  return m.frame;
}

bool Slice::may_reach(const Eigen::AlignedBox3d& world_box) const {
  if (world_box.isEmpty()) return false;
  if (azimuth_half_width >= M_PI) return true;
  // The circle around the box's corners projected on the sensor's XY plane, widened by the
  // margin, seen from the sensor's Z axis.
  Eigen::Vector2d corner[8];
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (int k = 0; k < 8; ++k) {
    corner[k] =
        (sensor_from_world * world_box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k))).head<2>();
    centre += corner[k] / 8.0;
  }
  double r = 0.0;
  for (const auto& p : corner) r = std::max(r, (p - centre).norm());
  r += position_margin_m;
  const Eigen::Vector2d c = centre;
  const double dxy = c.norm();
  if (dxy <= r) return true;
  const double half = std::asin(r / dxy);
  const double d = std::remainder(std::atan2(c.y(), c.x()) - azimuth_centre, 2.0 * M_PI);
  return std::abs(d) <= half + azimuth_half_width;
}

}  // namespace bml::sensors
