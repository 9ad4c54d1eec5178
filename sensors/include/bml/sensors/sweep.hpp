#pragma once
// One rolling-shutter frame: rays fire over time while the world and the sensor move.
//
// The frame's columns are split into time slices; before a slice is cast the caller's world
// callback poses the world at the slice's mid time (then the caster is committed). Per-column
// mode uses one slice per column. The sensor pose is evaluated at each column's firing time
// (beam offsets within a column, at most tens of microseconds, do not move the sensor).
#include <Eigen/Geometry>
#include <bml/sensors/firing_schedule.hpp>
#include <bml/sensors/noise_model.hpp>
#include <bml/sensors/point_frame.hpp>
#include <bml/sensors/ray_caster.hpp>
#include <functional>
#include <memory>

namespace bml::sensors {

struct SweepOptions {
  int slices = 64;
  bool per_column = false;
  // Frame index for the random streams and absolute start time of the frame (s).
  uint64_t frame = 0;
  double start_time_s = 0.0;
};

// Poses the world for absolute time t (update poses / vertices of the caster; no commit needed).
using WorldAtTime = std::function<void(double t, RayCaster& caster)>;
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
