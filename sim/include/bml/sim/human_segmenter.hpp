#pragma once
// Label-free segmentation of the captured person from LiDAR scans: the alternative to cropping
// the human points by their ground-truth label. Per scan: crop around the track's prediction,
// remove the ground (local plane fits over per-cell lowest points), cluster the rest
// (Euclidean) and keep the person-like cluster nearest to the prediction. Never reads the
// cloud's label, part or instance fields.
#include <Eigen/Geometry>
#include <bml/core/config.hpp>
#include <bml/dataset/point_cloud.hpp>
#include <cstdint>
#include <memory>
#include <vector>

namespace bml::sim {

struct SegmenterOptions {
  double cell_m = 0.5;                // ground grid cell
  double ground_tolerance_m = 0.15;   // points this close above the local ground are ground
  double foot_floor_m = 0.03;         // ground points above this, next to the person, are its feet
  double ground_reject_m = 0.3;       // a cell this far above its neighbours' ground holds no ground
  double ground_fit_radius_m = 2.0;   // local ground plane fits
  double ground_context_m = 2.5;      // ground seen around the clustered region
  double cluster_tolerance_m = 0.35;  // Euclidean clustering distance
  int min_cluster_points = 10;
  double max_speed_mps = 4.5;  // gate of the tracker: max_speed_mps * dt + gate_margin_m
  double gate_margin_m = 0.5;
  double start_radius_m = 1.0;        // gate of the first frame around the start position
  double lost_gate_growth_mps = 1.0;  // the gate widens while the person is lost
  double max_gate_m = 3.0;
  double min_height_m = 0.4, max_height_m = 2.4, max_width_m = 1.6;  // what a person-like cluster may measure

  template <class V>
  void visit(V& v) {
    v.field("cell_m", cell_m, cfg::doc("ground grid cell").in("m").above(0));
    v.field("ground_tolerance_m", ground_tolerance_m,
            cfg::doc("points this close above the local ground are ground").in("m").above(0));
    v.field("foot_floor_m", foot_floor_m,
            cfg::doc("points between this height (or twice the ground's roughness) and ground_tolerance_m "
                     "within cluster_tolerance_m of the person join it (its feet)")
                .in("m")
                .at_least(0));
    v.field(
        "ground_reject_m", ground_reject_m,
        cfg::doc("a cell whose lowest point is this far above the ground of its neighbours holds no ground")
            .in("m")
            .above(0));
    v.field("ground_fit_radius_m", ground_fit_radius_m,
            cfg::doc("radius of the local ground plane fits").in("m").above(0));
    v.field("ground_context_m", ground_context_m,
            cfg::doc("ground seen beyond the clustered region, for the ground estimate").in("m").at_least(0));
    v.field("cluster_tolerance_m", cluster_tolerance_m,
            cfg::doc("Euclidean clustering distance").in("m").above(0));
    v.field("min_cluster_points", min_cluster_points,
            cfg::doc("fewest points of a cluster").range(1, 1000000));
    v.field("max_speed_mps", max_speed_mps,
            cfg::doc("fastest the person moves (tracker gate)").in("m/s").above(0));
    v.field("gate_margin_m", gate_margin_m,
            cfg::doc("gate radius beyond max_speed_mps * dt").in("m").above(0));
    v.field(
        "start_radius_m", start_radius_m,
        cfg::doc("how far from the start position the person may be in the first frame").in("m").above(0));
    v.field("lost_gate_growth_mps", lost_gate_growth_mps,
            cfg::doc("growth of the gate per second while the person is lost").in("m/s").at_least(0));
    v.field("max_gate_m", max_gate_m, cfg::doc("largest gate radius").in("m").above(0));
    v.field("min_height_m", min_height_m,
            cfg::doc("least vertical extent of a person-like cluster").in("m").above(0));
    v.field("max_height_m", max_height_m,
            cfg::doc("highest a person-like cluster reaches above the ground").in("m").above(0));
    v.field("max_width_m", max_width_m,
            cfg::doc("widest horizontal extent of a person-like cluster").in("m").above(0));
  }
};

// InputError for options the segmenter cannot use (checks a config reader does not make).
void validate(const SegmenterOptions& options);

// Tracks one person through a sequence of scans. Deterministic; one instance per thread.
class HumanSegmenter {
 public:
  // `start_world`: where the person stands in the first frame (world frame, Z up), like a user's click.
  HumanSegmenter(const SegmenterOptions& options, const Eigen::Vector3d& start_world);
  ~HumanSegmenter();
  HumanSegmenter(HumanSegmenter&&) noexcept;
  HumanSegmenter& operator=(HumanSegmenter&&) noexcept;

  // Indices (ascending, into `cloud`) of the points of the tracked person in this scan; empty when
  // the person is not found (fully occluded, dropped frame = empty cloud). `cloud` is in the sensor
  // frame; world_from_sensor maps it to the world (Z up). `t` is the frame time in seconds (monotonic).
  std::vector<uint32_t> next(const dataset::PointCloud& cloud, const Eigen::Isometry3d& world_from_sensor,
                             double t);
  // The track's current estimate of the person's centroid (world), after the last next(); the
  // prediction while the person is lost.
  Eigen::Vector3d position() const;
  // Whether the last next() found the person.
  bool found() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bml::sim
