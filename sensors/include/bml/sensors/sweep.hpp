#pragma once
// One rolling-shutter frame: rays fire over time while the world and the sensor move.
//
// The frame's columns are split into time slices; before a slice is cast the caller's world
// callback poses the world at the slice's mid time (then the caster is committed). Per-column
// mode uses one slice per column. The sensor pose is evaluated at each column's firing time
// (beam offsets within a column, at most tens of microseconds, do not move the sensor).
//
// Culling: a slice's rays fan out over a narrow azimuth sector, so a world callback may skip
// posing (and disable) a deforming body whose bounds no ray of the slice can reach, and the
// sweep skips casting a slice that cannot reach the committed scene's bounds (or the region of
// interest). Both tests are conservative: culled and unculled sweeps give the same points.
#include <Eigen/Geometry>
#include <bml/sensors/firing_schedule.hpp>
#include <bml/sensors/noise_model.hpp>
#include <bml/sensors/point_frame.hpp>
#include <bml/sensors/ray_caster.hpp>
#include <functional>
#include <memory>
#include <optional>

namespace bml::sensors {

// The time slice about to be cast: its mid time, columns, and a conservative reach test.
struct Slice {
  double t = 0.0;  // absolute mid time (s)
  int first_column = 0, end_column = 0;
  // False only when no ray of this slice (with jitter and sensor motion) can meet the box.
  bool may_reach(const Eigen::AlignedBox3d& world_box) const;

  // Sector of the slice's rays about the sensor's Z axis, in the mid-slice sensor frame.
  Eigen::Isometry3d sensor_from_world = Eigen::Isometry3d::Identity();
  double azimuth_centre = 0.0, azimuth_half_width = 3.2;  // rad; >= pi means every direction
  double position_margin_m = 0.0;                         // beam origins and sensor travel
};

// One slice's rays on the posed, committed world, for work that needs the same rays at the
// same times (SweepOptions::after_slice): rays [begin, end) of `local` (the frame's
// sensor-frame rays), and the world-from-sensor pose of each column from slice.first_column.
struct SliceRays {
  const Slice& slice;
  const RayBatch& local;
  size_t begin, end;
  const std::vector<Eigen::Isometry3d>& column_pose;
};

struct SweepOptions {
  int slices = 64;
  bool per_column = false;
  // Frame index for the random streams and absolute start time of the frame (s).
  uint64_t frame = 0;
  double start_time_s = 0.0;
  // Skip slices whose rays cannot reach the scene's bounds.
  bool cull = true;
  // When set (world frame), only slices that can reach this box are cast at all.
  std::optional<Eigen::AlignedBox3d> region;
  // Called for every slice that is cast, after its points are made (the caster still posed).
  std::function<void(const SliceRays&)> after_slice;
  // False: no points, only the world posed slice by slice for after_slice.
  bool cast = true;
};

// Poses the world for the slice (update poses / vertices of the caster; no commit needed).
using WorldAtTime = std::function<void(const Slice& slice, RayCaster& caster)>;
// World-from-sensor pose at absolute time t.
using SensorPoseAtTime = std::function<Eigen::Isometry3d(double t)>;

class Sweep {
 public:
  // noise = nullptr gives clean ranges with every hit kept.
  Sweep(const FiringSchedule& schedule, const NoiseModel* noise);
  ~Sweep();

  // Simulates one frame; the returned frame stays valid until the next run().
  const PointFrame& run(RayCaster& caster, const WorldAtTime& world, const SensorPoseAtTime& pose,
                        const SweepOptions& options);
  // Slice boundaries as column indices (size slices + 1).
  std::vector<int> slice_columns(const SweepOptions& options) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bml::sensors
