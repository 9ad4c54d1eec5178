#include "bml/sim/occlusion_meter.hpp"

namespace bml::sim {

OcclusionMeter::OcclusionMeter(const sensors::FiringSchedule& schedule, int slices)
    : sweep_(schedule, nullptr), slices_(slices), period_s_(schedule.frame_period_s()) {}

OcclusionSample OcclusionMeter::measure(World& world, const sensors::SensorPoseAtTime& pose, uint64_t frame,
                                        double start_time_s) {
  sensors::SweepOptions o;
  o.slices = slices_ > 0 ? slices_ : 1;
  o.per_column = slices_ == 0;
  o.frame = frame;
  o.start_time_s = start_time_s;
  // Only rays that can reach the subject can count.
  o.region = world.subject_bounds(start_time_s, start_time_s + period_s_);
  const auto world_at = [&](const sensors::Slice& slice, sensors::RayCaster&) { world.pose(slice); };

  // Subject returns per part, with and without the other geometry.
  std::array<int, 24> with{}, without{};
  const auto count = [](const sensors::PointFrame& f, std::array<int, 24>& parts) {
    int n = 0;
    for (size_t i = 0; i < f.size(); ++i)
      if (f.semantic[i] == static_cast<uint8_t>(sensors::SemanticClass::Human)) {
        ++n;
        if (f.body_part[i] >= 0 && f.body_part[i] < 24) ++parts[f.body_part[i]];
      }
    return n;
  };
  OcclusionSample s;
  s.visible = count(sweep_.run(world.full(), world_at, pose, o), with);
  s.unoccluded = count(sweep_.run(world.subject_only(), world_at, pose, o), without);
  s.ratio =
      s.unoccluded > 0 ? 1.0 - static_cast<double>(std::min(s.visible, s.unoccluded)) / s.unoccluded : 0.0;
  for (int p = 0; p < 24; ++p)
    s.part_visibility[p] = without[p] > 0 ? std::min(1.0, static_cast<double>(with[p]) / without[p]) : -1.0;
  return s;
}

}  // namespace bml::sim
