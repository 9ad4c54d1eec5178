#pragma once
// Training windows from a generated dataset (docs/dataset-format.md): T consecutive frames of one
// sequence, each frame's human points resampled to N, centred, with the ground truth and the packed
// multi-level targets M_l (method doc §1, §5, §11).
//
// Frames of the arrays of a Window:
// - points, joints, targets: the sensor frame (metres, Z up) minus the per-frame `offset`, i.e.
//   "centred sensor frame"; sensor-frame value = centred value + offset[t].
// - offset: the sensor frame.
// - poses: SMPL axis-angle in parent frames as in motion.npz, except the root (joint 0), which is
//   re-expressed in the sensor-aligned body frame (bodies/frames.hpp) so that it matches the
//   sensor-frame points; untouched by centring.
// - trans: SMPL root translation in the SMPL body frame, as in motion.npz; untouched by centring.
// With WindowOptions::canonical_azimuth the "centred sensor frame" of frame t is also turned by
// Rz(-view_yaw(offset[t])) about Z, so every subject lies on the sensor's +X axis: sensor-frame
// value = Rz(view_yaw) centred value + offset[t], and the root turns with it (view_root_turn).
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "bml/capture/levels.hpp"
#include "bml/capture/point_sampling.hpp"
#include "bml/capture/trajectory.hpp"
#include "bml/core/npy.hpp"

namespace bml::capture {

enum class Split { kTrain, kVal, kAll };

// What a placeholder frame (dropped, or no human points) holds.
enum class DropFill {
  kZeros,           // all-zero points
  kRepeatPrevious,  // the points of the previous valid frame of the window (else the next one)
};

enum class Centering {
  kPointsCentroid,  // mean of each frame's visible points, gaps interpolated, Gaussian-smoothed
  kGtPelvis,        // GT joint 0 per frame (LiDARCap-style `gt_trans`: leaks ground truth)
  kNone,            // offset 0: the raw sensor frame
};

struct WindowOptions {
  int frames = 32;  // T
  int stride = 32;  // frames between window starts (= T: non-overlapping)
  // Keep one last window that runs past the sequence end, its missing frames repeating the last frame.
  bool pad_tail = false;
  SamplingOptions sampling;
  DropFill drop_fill = DropFill::kZeros;
  Centering centering = Centering::kPointsCentroid;
  // Gaussian sigma (frames) smoothing the per-frame centroids over the window; 0 = per-frame mean
  // (LiveHPS `frame_mean`), infinity = one centroid for the whole window.
  double centroid_sigma = 2.0;
  LevelSchedule levels;  // levels.frames must equal frames
  // Turn each frame about the sensor's Z so that its offset lies on +X (see the top of this file).
  bool canonical_azimuth = false;
  uint64_t seed = 0;  // random sampling draws: stream (seed, sequence number, "capture/points")
};

// One window of T frames; see the top of this file for the frame of each array.
struct Window {
  std::string sequence;  // "seq_000042"
  int start = 0;         // first frame in the sequence
  int frames = 0;        // T
  int points_per_frame = 0;

  std::vector<float> points;         // (T, N, 3) centred sensor frame
  std::vector<uint8_t> valid;        // (T,) 1 = real points; 0 = dropped or empty (placeholder)
  std::vector<uint8_t> dropped;      // (T,) motion.npz `dropped`
  std::vector<uint8_t> padded;       // (T,) 1 = past the sequence end (pad_tail), repeats the last frame
  std::vector<int32_t> frame_index;  // (T,) sequence frame each slot holds
  std::vector<int32_t> raw_points;   // (T,) human points in the PCD before resampling
  std::vector<float> offset;         // (T, 3) sensor frame; subtracted from points and joints
  std::vector<float> joints;         // (T, 24, 3) GT joints, centred sensor frame
  // (T, 24, 3) GT SMPL axis-angle; the root (joint 0) in the sensor-aligned body frame
  // (bodies/frames.hpp root_to_sensor_aligned), the others relative to their parents.
  std::vector<float> poses;
  std::vector<float> trans;         // (T, 3) GT SMPL root translation, SMPL body frame
  std::vector<float> betas;         // (10,)
  std::vector<float> occlusion;     // (T,) external occlusion ratio
  std::vector<Trajectory> targets;  // per level, coarse first: (M_l, 24 * 9), centred sensor frame
  bool canonical_azimuth = false;   // loaded with WindowOptions::canonical_azimuth
};

// The azimuth (radians) of a sensor-frame offset (x, y, z): atan2(y, x), 0 at the origin. With
// canonical_azimuth a frame is turned by its negative.
double view_yaw(const float* offset);
// The rotation that turns a root in the canonical frame (root_to_sensor_aligned of the turned
// sensor frame) back into the sensor-aligned body frame: R_wb^T Rz(yaw) R_wb, applied on the left.
Eigen::Matrix3d view_root_turn(double yaw);

// Frame t of the window's frame back in the dataset's: `joints` (24 x 3, centred and, with
// canonical_azimuth, turned) into the sensor frame (`sensor_joints`, 24 x 3), and `root` (a root
// rotation as the window holds it) into the sensor-aligned body frame, in place.
void uncentre_frame(const Window& window, int t, const float* joints, float* sensor_joints,
                    Eigen::Matrix3d& root);

// Fraction of the window's frames that hold human points (valid); 0 for a window without frames.
double visible_fraction(const Window& window);

// A window of the dataset: which sequence (position in sequences()) and which first frame.
struct WindowRef {
  int sequence = 0;
  int start = 0;
};

// First frames of the windows over a sequence of `sequence_frames` frames (see WindowOptions).
std::vector<int> window_starts(int sequence_frames, int frames, int stride, bool pad_tail);

// A permutation of 0..count-1, a pure function of (seed, epoch).
std::vector<size_t> epoch_order(size_t count, uint64_t seed, uint64_t epoch);

// The per-frame offsets (T x 3, sensor frame) for kPointsCentroid: `centroids` (T x 3) are the frame
// means, used only where `has_points`; gaps are interpolated linearly (held at the ends), then
// smoothed with a Gaussian of `sigma` frames (weights renormalised at the window edges). No frame
// with points gives zeros.
Eigen::MatrixXd smooth_centroids(const Eigen::MatrixXd& centroids, const std::vector<uint8_t>& has_points,
                                 double sigma);

class WindowDataset {
 public:
  // Reads DIR/manifest.json (its metadata.splits and file list). InputError naming the path for a
  // directory without a manifest, a manifest without splits, or a sequence without human/ files.
  WindowDataset(std::filesystem::path dir, WindowOptions options, Split split = Split::kTrain);

  const std::filesystem::path& dir() const { return dir_; }
  const WindowOptions& options() const { return options_; }
  // Sequence names of the split, sorted; their frame counts.
  const std::vector<std::string>& sequences() const { return sequences_; }
  const std::vector<int>& sequence_frames() const { return frames_; }
  // Every window of the split, by sequence then start.
  const std::vector<WindowRef>& windows() const { return windows_; }
  size_t size() const { return windows_.size(); }
  // The shuffled window order of an epoch (seed = options().seed).
  std::vector<size_t> epoch_order(uint64_t epoch) const;
  // The text of manifest.json (it checksums every file: the identity of the dataset's bytes).
  const std::string& manifest_text() const { return manifest_text_; }

  // All windows of sequence `sequence` (position in sequences()), in start order. Thread-safe;
  // frames are read in parallel (oneTBB). InputError naming the file for a bad or inconsistent file.
  std::vector<Window> load_sequence(int sequence) const;
  // One window (reads its sequence's motion.npz and the PCDs of its frames).
  Window load(size_t window) const;

 private:
  std::vector<Window> load_windows(int sequence, const std::vector<int>& starts) const;

  std::filesystem::path dir_;
  WindowOptions options_;
  LevelBuilder builder_;
  std::string manifest_text_;
  std::vector<std::string> sequences_;
  std::vector<int> frames_;
  std::vector<WindowRef> windows_;
};

// Sequence number of "seq_000042" (42); InputError for another name.
uint64_t sequence_number(const std::string& name);

// A (4, 4) transform of a motion.npz (world_from_sensor, world_from_body); InputError naming
// `origin` when missing or of another shape.
Eigen::Matrix4d motion_transform(const npy::Archive& motion, const std::string& key,
                                 const std::string& origin);

}  // namespace bml::capture
