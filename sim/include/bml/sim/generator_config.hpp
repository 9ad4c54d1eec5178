#pragma once
// The config of `bmlicap generate`: how many sequences of how many frames, the
// sensor, the scene, and what to write.
#include <bml/core/config.hpp>
#include <bml/scenes/rig.hpp>
#include <bml/scenes/scene_spec.hpp>
#include <bml/sensors/sensor_spec.hpp>
#include <bml/sim/human_segmenter.hpp>
#include <cstdint>
#include <string>

namespace bml::sim {

struct DatasetSection {
  uint64_t seed = 1;
  int sequences = 4;
  int frames = 30;
  int slices = 64;             // rolling-shutter time slices per sweep
  double val_fraction = 0.25;  // every sequence whose index hashes below this is "val"

  template <class V>
  void visit(V& v) {
    v.field("seed", seed, cfg::doc("master seed; sequence i is a pure function of (config, seed, i)"));
    v.field("sequences", sequences, cfg::doc("number of sequences").range(1, 10000000));
    v.field("frames", frames, cfg::doc("frames per sequence (at most limits.max_frames)").range(1, 100000000));
    v.field("slices", slices,
            cfg::doc("rolling-shutter time slices per sweep (0 = one per column)").range(0, 100000));
    v.field("val_fraction", val_fraction,
            cfg::doc("fraction of sequences in the validation split").range(0, 1));
  }
};

struct OutputSpec {
  bool frame_pcd = true;  // the whole scan
  bool human_pcd = true;  // the subject's points (ground-truth labels)
  bool kitti_bin = false;
  bool range_exr = false;

  template <class V>
  void visit(V& v) {
    v.field("frame_pcd", frame_pcd, cfg::doc("write every scan as frames/NNNNNN.pcd"));
    v.field("human_pcd", human_pcd, cfg::doc("write the subject's points as human/NNNNNN.pcd"));
    v.field("kitti_bin", kitti_bin, cfg::doc("also write KITTI .bin scans"));
    v.field("range_exr", range_exr, cfg::doc("also write OpenEXR range images (range, intensity, label)"));
  }
};

// Where human/ comes from: the ground-truth labels (as the public datasets crop), or the
// label-free segmenter (ground removal, clustering, tracking), scored per frame against the labels.
struct CropSpec {
  std::string method = "labels";
  SegmenterOptions segmenter;

  template <class V>
  void visit(V& v) {
    v.field("method", method,
            cfg::doc("human/ points: by ground-truth label, or segmented without labels").one_of({"labels", "segmented"}));
    v.section("segmenter", segmenter, "label-free segmentation (method: segmented)");
  }
};

// Caps checked before anything is written (rays, frames) and per frame (points).
struct LimitsSection {
  int64_t max_rays_per_frame = 20'000'000;
  int64_t max_points_per_frame = 5'000'000;
  int max_frames = 100'000;

  template <class V>
  void visit(V& v) {
    v.field("max_rays_per_frame", max_rays_per_frame,
            cfg::doc("most rays one frame may cast (beams x columns x footprint sub-rays)").above(0));
    v.field("max_points_per_frame", max_points_per_frame, cfg::doc("most points one frame may hold").above(0));
    v.field("max_frames", max_frames, cfg::doc("most frames per sequence").above(0));
  }
};

struct GeneratorConfig {
  DatasetSection dataset;
  sensors::SensorSpec sensor;
  std::vector<scenes::RigSensorSpec> rig;
  scenes::SceneSpec scene;
  OutputSpec output;
  CropSpec crop;
  LimitsSection limits;

  template <class V>
  void visit(V& v) {
    v.section("dataset", dataset, "size and seed of the dataset");
    v.section("sensor", sensor, "the LiDAR");
    v.list("rig", rig, "further sensors scanning at the same time, at the primary sensor's frame rate");
    v.section("scene", scene, "ground, occluders, subject, randomisation");
    v.section("output", output, "files written per sequence");
    v.section("crop", crop, "how the subject's points (human/) are cut from each scan");
    v.section("limits", limits, "resource caps of a generation run");
  }
};

}  // namespace bml::sim
