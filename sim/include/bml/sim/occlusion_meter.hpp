#pragma once
// Exact external occlusion of one frame: the same clean rays are cast against
// the whole world and against the subject alone (at the same firing times);
// ratio = 1 - (subject returns with occluders) / (subject returns without).
// Per-part visibility is the same ratio per SMPL body part; parts with no
// return even without occluders are self-occluded (reported apart, -1).
#include <array>
#include <bml/sensors/firing_schedule.hpp>
#include <bml/sensors/sweep.hpp>
#include <bml/sim/world.hpp>

namespace bml::sim {

struct OcclusionSample {
  double ratio = 0.0;  // external occlusion in [0, 1]; 0 when the subject has no return at all
  int visible = 0;     // subject returns with occluders
  int unoccluded = 0;  // subject returns without occluders
  std::array<double, 24> part_visibility{};  // fraction of each part's returns kept, -1 = self-occluded
};

class OcclusionMeter {
 public:
  OcclusionMeter(const sensors::FiringSchedule& schedule, int slices);
  OcclusionSample measure(World& world, const sensors::SensorPoseAtTime& pose, uint64_t frame,
                          double start_time_s);

 private:
  sensors::Sweep sweep_;
  int slices_;
  double period_s_;
};

}  // namespace bml::sim
