#include "bml/sensors/firing_schedule.hpp"

#include <algorithm>
#include <cmath>

namespace bml::sensors {

void RayBatch::resize(size_t n) {
  for (auto* v : {&ox, &oy, &oz, &dx, &dy, &dz}) v->resize(n);
  t.resize(n);
  beam.resize(n);
  column.resize(n);
}

void RayBatch::reserve(size_t n) {
  for (auto* v : {&ox, &oy, &oz, &dx, &dy, &dz}) v->reserve(n);
  t.reserve(n);
  beam.reserve(n);
  column.reserve(n);
}

void packet_layout(size_t columns, size_t beams, size_t subs, PacketLayout& out) {
  constexpr size_t kTile = 16;
  out.position.resize(columns * beams * subs);
  out.tile_begin.clear();
  uint32_t next = 0;
  for (size_t q0 = 0; q0 < columns; q0 += kTile) {
    const size_t q1 = std::min(columns, q0 + kTile);
    for (size_t b0 = 0; b0 < beams; b0 += kTile) {
      out.tile_begin.push_back(next);
      for (size_t b = b0; b < std::min(beams, b0 + kTile); ++b) {
        for (size_t s = 0; s < subs; ++s) {
          for (size_t q = q0; q < q1; ++q) out.position[(q * beams + b) * subs + s] = next++;
        }
      }
    }
  }
  out.tile_begin.push_back(next);
}

FiringSchedule::FiringSchedule(const SensorModel& model) : model_(model) {
  model_.validate();
}

double FiringSchedule::column_time(int column) const {
  return column * model_.pattern.column_period_s();
}

const RayBatch& FiringSchedule::rays(uint64_t frame) const {
  // Spinning patterns repeat every frame; Risley patterns depend on the frame.
  const bool repeats = model_.pattern.kind == ScanPattern::Kind::Spinning;
  if (cached_frame_ == ~uint64_t{0} || (!repeats && cached_frame_ != frame)) {
    rays(frame, 0, columns(), cached_);
    cached_frame_ = frame;
  }
  return cached_;
}

void FiringSchedule::rays(uint64_t frame, int c0, int c1, RayBatch& out) const {
  out.resize(static_cast<size_t>(c1 - c0) * model_.beams.size());
  fill(frame, c0, c1, out, 0);
}

void FiringSchedule::fill(uint64_t frame, int c0, int c1, RayBatch& out, size_t offset) const {
  const ScanPattern& p = model_.pattern;
  const size_t nb = model_.beams.size();
  const Eigen::Isometry3d& mount = model_.lidar_to_sensor;
  const double sign = p.clockwise ? -1.0 : 1.0;
  for (int c = c0; c < c1; ++c) {
    const double tc = column_time(c);
    // Head azimuth and pointing offset of this column (Risley: the prism deflection).
    double head = 0.0, defl_az = 0.0, defl_el = 0.0;
    if (p.kind == ScanPattern::Kind::Spinning) {
      head = sign * 2.0 * M_PI * c / p.columns;
    } else {
      const double t_abs = frame * p.frame_period_s() + tc;
      const auto& prisms = p.risley.prisms;
      size_t first = 0;
      if (p.risley.panoramic && !prisms.empty()) {
        head = 2.0 * M_PI * prisms[0].rate_hz * t_abs + prisms[0].phase_rad;
        defl_el = p.risley.centre_elevation_rad;
        first = 1;
      }
      for (size_t k = first; k < prisms.size(); ++k) {
        const double phi = 2.0 * M_PI * prisms[k].rate_hz * t_abs + prisms[k].phase_rad;
        if (!p.risley.panoramic) defl_az += prisms[k].deflection_rad * std::cos(phi);
        defl_el += prisms[k].deflection_rad * std::sin(phi);
      }
    }
    const double ch = std::cos(head), sh = std::sin(head);
    for (size_t b = 0; b < nb; ++b) {
      const Beam& beam = model_.beams[b];
      const double az = head + defl_az + beam.azimuth_offset_rad;
      const double el = defl_el + beam.elevation_rad;
      const Eigen::Vector3d dir_l(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const Eigen::Vector3d org_l(ch * beam.origin_m.x() - sh * beam.origin_m.y(),
                                  sh * beam.origin_m.x() + ch * beam.origin_m.y(), beam.origin_m.z());
      const Eigen::Vector3d dir = mount.linear() * dir_l;
      const Eigen::Vector3d org = mount * org_l;
      const size_t i = offset + static_cast<size_t>(c - c0) * nb + b;
      out.ox[i] = static_cast<float>(org.x());
      out.oy[i] = static_cast<float>(org.y());
      out.oz[i] = static_cast<float>(org.z());
      out.dx[i] = static_cast<float>(dir.x());
      out.dy[i] = static_cast<float>(dir.y());
      out.dz[i] = static_cast<float>(dir.z());
      out.t[i] = tc + beam.time_offset_s;
      out.beam[i] = static_cast<uint16_t>(b);
      out.column[i] = static_cast<uint32_t>(c);
    }
  }
}

}  // namespace bml::sensors
