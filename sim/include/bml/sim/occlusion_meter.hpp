#pragma once
// Exact external occlusion of one frame: the clean (noiseless) rays of the frame that can meet
// the subject are cast against the whole world; those stopped by other geometry are cast again
// against the subject alone (at the same firing times), and a ray that meets the subject or
// nothing in the whole world meets the same in the subject alone.
// ratio = 1 - (subject returns with occluders) / (subject returns without).
// Per-part visibility is the same ratio per SMPL body part; parts with no
// return even without occluders are self-occluded (reported apart, -1).
#include <array>
#include <bml/sensors/firing_schedule.hpp>
#include <bml/sensors/sweep.hpp>
#include <bml/sim/world.hpp>
#include <vector>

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

  // One frame on its own: the world posed slice by slice (`slices` of the constructor).
  OcclusionSample measure(World& world, const sensors::SensorPoseAtTime& pose, uint64_t frame,
                          double start_time_s);

  // The same inside another sweep of this schedule, which poses the world: begin(), then that
  // sweep with after_slice calling add() (its slices give the firing times), then finish().
  void begin(World& world, double start_time_s);
  void add(World& world, const sensors::SliceRays& rays);
  OcclusionSample finish() const;

 private:
  sensors::Sweep sweep_;
  int slices_;
  double period_s_;
  Eigen::AlignedBox3f region_;
  std::array<int, 24> with_{}, without_{};
  int visible_ = 0, unoccluded_ = 0;
  sensors::RayBatch rays_, blocked_;
  std::vector<sensors::Hit> hits_;
};

}  // namespace bml::sim
