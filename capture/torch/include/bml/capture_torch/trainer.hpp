#pragma once
// Training, inference and encoder pre-training of BMLiCap on generated datasets
// (docs/dataset-format.md). No LibTorch in this header: the CLI and the run pipeline call these.
//
// Training writes into `out`: last.pt (every epoch, atomic), best.pt (lowest validation MPJPE),
// metrics.jsonl and metrics.csv (one row per epoch), resolved config in each checkpoint; in a
// distributed run, ranks r > 0 write only last.rank<r>.pt (their parameters, equal to rank 0's). A run
// killed at any point and restarted with `resume` continues from the last finished epoch and
// ends with the same parameters as an uninterrupted run (every random draw is keyed by the
// seed and the epoch; thread count and device must stay the same). On the CPU a run is bit-for-bit
// reproducible; on CUDA, LibTorch's kernels are not, and runs agree only to rounding.
#include <bml/capture/train_config.hpp>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace bml::capture_torch {

// The device the networks run on: "cpu", "cuda" (CUDA device 0) or "cuda:N". A run's empty
// device means the process default, "cpu" unless set_default_device changed it (bmlicap --device).
// Both throw InputError for a malformed name or a device this LibTorch build or machine lacks.
void check_device(const std::string& name);
void set_default_device(const std::string& name);
const std::string& default_device();
// The LibTorch version and whether CUDA is usable, on one line.
std::string torch_build_info();

struct TrainRun {
  std::filesystem::path data;  // generated dataset
  std::filesystem::path out;   // checkpoints and logs
  bool resume = false;
  int threads = 1;     // LibTorch intra-op threads
  std::string device;  // cpu | cuda | cuda:N; empty = default_device()
  int max_epochs = 0;  // stop after this many epochs of this call (0 = run to config.epochs)
  // Distributed data parallel over c10d Gloo: world_size processes, rank of this one, and the
  // rendezvous "host:port" of rank 0's store.
  int world_size = 1;
  int rank = 0;
  std::string master = "127.0.0.1:29500";
  bool quiet = false;  // no progress bar
};

struct EpochRecord {
  int epoch = 0;  // 1-based
  int64_t step = 0;
  double lr = 0, loss = 0, loss_motion = 0, loss_theta = 0, loss_fk = 0;
  double val_mpjpe_mm = 0;     // MMA joints, root-aligned (joint 0)
  double val_mpjpe_fk_mm = 0;  // FK of the predicted rotations, beta = 0, root-aligned
  double val_pa_mpjpe_mm = 0;
  double seconds = 0;
};

struct TrainSummary {
  std::vector<EpochRecord> history;
  double best_val_mpjpe_mm = 0;
  double mean_pose_mpjpe_mm = 0;  // the mean training pose, root-aligned, on the validation set
  int64_t parameters = 0;
  size_t train_windows = 0, val_windows = 0;
  std::filesystem::path best, last;
};

TrainSummary train(const capture::TrainConfig& config, const TrainRun& run);

struct InferRun {
  std::filesystem::path data;
  std::filesystem::path checkpoint;  // best.pt or last.pt of a training run
  std::filesystem::path out;         // one <sequence>.npz per sequence
  std::string split = "val";         // train | val | all
  int threads = 1;
  std::string device;  // empty = default_device(); a checkpoint runs on any device
  int refine_steps = 0;  // 0 = the checkpoint's
  int stride = 0;        // frames between window starts; 0 = the checkpoint's infer_stride
  std::string blend;     // central | mean; empty = the checkpoint's infer_blend
  int flip = -1;         // 1 on, 0 off, -1 the checkpoint's infer_flip
};

struct InferSummary {
  int sequences = 0;
  long frames = 0;
  double seconds = 0;
  double frames_per_second() const { return seconds > 0 ? frames / seconds : 0; }
};

// Sliding windows (config.infer_stride) over every sequence of the split; each frame takes the
// prediction of the window where it sits most centrally (infer_blend central) or the mean of all
// its windows' weighted by centrality, rotations by their chordal mean (mean). With infer_flip each
// window's prediction is the mean of its own and its mirror image's, mirrored back. Writes, per
// sequence, npz arrays in the SMPL convention: poses (F, 72) axis-angle (body frame of the dataset), trans (F, 3), betas
// (zero), joints (F, 24, 3) sensor frame, joints_fk (F, 24, 3) sensor frame, fps, frames.
InferSummary infer(const InferRun& run);

struct PretrainRun {
  std::filesystem::path data;
  std::filesystem::path out;  // encoder.pt, pretrain.pt, pretrain_metrics.jsonl
  int threads = 1;
  std::string device;  // empty = default_device()
  bool quiet = false;
};

struct PretrainSummary {
  double val_part_accuracy = 0;  // per-point body-part accuracy
  double val_joint_mm = 0;       // mean joint error of the regression head
  size_t train_frames = 0, val_frames = 0;
  std::filesystem::path encoder;
};

// Single-frame pre-training of PointNet++ on the dataset's human instances: per-point body-part
// segmentation (the PCD `part` field) and joint regression; encoder.pt is what `encoder:` loads.
PretrainSummary pretrain(const capture::TrainConfig& config, const PretrainRun& run);

// Inference throughput of the config's model (eval mode, random clouds of config.points points,
// batches of config.batch windows): frames per second, timed for at least `min_seconds`, each
// batch's output read back to the host.
double inference_frames_per_second(const capture::TrainConfig& config, int threads, double min_seconds,
                                   const std::string& device = {});

}  // namespace bml::capture_torch
