#pragma once
// The config of `bmlicap train` / `infer` / `pretrain` (method doc §11, §15): model size and
// switches, input pipeline, optimiser and loss weights. Plain data, no LibTorch, so the run
// config can hold it; capture_torch turns it into modules.
#include <bml/capture/window_dataset.hpp>
#include <bml/core/config.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace bml::capture {

struct TrainConfig {
  // Model.
  std::string architecture = "bmlicap";
  std::string model = "tiny";
  std::string ik_feature = "pointnet";
  std::string rot6d = "column";
  bool mask_same_level_causal = false;
  bool span_features = false;
  bool handles_as_offsets = false;
  int refine_steps = 1;
  // Ablation switches (method doc §12): level strides, how coarse levels are fitted, the block mask, MMA.
  std::vector<int> level_strides = {4, 2, 1};
  std::string level_fit = "tad";
  bool block_mask = true;
  bool mma = true;
  cfg::FilePath encoder;  // pre-trained PointNet++ weights (bmlicap pretrain), optional
  bool freeze_encoder = false;

  // Input pipeline.
  int window = 16;
  int stride = 8;
  int points = 512;
  std::string sampling = "random";
  std::string centering = "points";
  std::string drop_fill = "repeat";
  double min_visible = 0.5;
  bool augment_yaw = false;
  bool canonical_azimuth = false;
  bool augment_mirror = false;
  int infer_stride = 8;
  std::string infer_blend = "central";
  bool infer_flip = false;

  // Optimisation.
  int epochs = 30;
  int batch = 8;
  double lr = 2.5e-4;
  double weight_decay = 1e-4;
  std::string schedule = "cosine";
  int warmup_steps = 50;
  double grad_clip = 1.0;
  uint64_t seed = 20261212;
  std::string select_best = "pose";

  // Loss.
  double w_motion = 0.5;
  double w_theta = 1.0;
  double w_fk = 1.0;
  std::string theta_loss = "rotmat";
  std::string fk_loss = "squared";
  std::string motion_loss = "squared";
  std::string theta_norm = "squared";
  std::string betas = "zero";
  bool mask_end_handles = false;
  std::string motion_loss_on = "refined";

  // Pre-training of the encoder on single frames.
  int pretrain_epochs = 10;
  int pretrain_batch = 32;
  double pretrain_lr = 1e-3;
  std::string pretrain_schedule = "constant";

  template <class V>
  void visit(V& v) {
    v.field("architecture", architecture,
            cfg::doc("bmlicap, or a baseline on the same data path: lidarcap (PointNet++ + biGRU + STGCN IK), "
                     "livehps (PointNet + biGRU + STGCN IK)")
                .one_of({"bmlicap", "lidarcap", "livehps"}));
    v.field("model", model, cfg::doc("network size").one_of({"tiny", "small", "paper"}));
    v.field("ik_feature", ik_feature,
            cfg::doc("per-frame feature fed to the IK solver").one_of({"pointnet", "tmt"}));
    v.field("rot6d", rot6d, cfg::doc("6D rotation layout (never mix checkpoints)").one_of({"column", "row"}));
    v.field("mask_same_level_causal", mask_same_level_causal,
            cfg::doc("motion tokens also causal within their own level"));
    v.field("span_features", span_features,
            cfg::doc("motion tokens also carry the mean PointNet++ feature of their anchor's span (the frames "
                     "nearest to it), so each starts from its own frames, not only a learned query"));
    v.field("handles_as_offsets", handles_as_offsets, cfg::doc("store handles as offsets from anchors"));
    v.field("refine_steps", refine_steps, cfg::doc("TMT+MMA passes (1 = single pass)").range(1, 8));
    v.field("level_strides", level_strides,
            cfg::doc("frame stride of each motion level, coarse first, ending in 1 ([1]: one level)").range(1, 256));
    v.field("level_fit", level_fit,
            cfg::doc("chains of the levels: tad (the method), natural (spline through the anchors, \"no TAD\"), "
                     "linear (keyframes), dct or bspline (the window as that representation reconstructs it "
                     "with the level's budget)")
                .one_of({"tad", "natural", "linear", "dct", "bspline"}));
    v.field("block_mask", block_mask, cfg::doc("block-wise causal attention mask (false: full attention)"));
    v.field("mma", mma, cfg::doc("Multi-level Motion Aggregator (false: joints from the finest level)"));
    v.field("encoder", encoder,
            cfg::doc("pre-trained PointNet++ checkpoint (bmlicap pretrain); empty = none").existing());
    v.field("freeze_encoder", freeze_encoder,
            cfg::doc("keep the pre-trained encoder fixed (weights and batch-norm statistics); its features are "
                     "computed once per window, so a step runs only the temporal model and the IK"));
    v.field("window", window, cfg::doc("frames per window T (16 or 32 in the paper)").range(8, 256));
    v.field("stride", stride, cfg::doc("frames between training window starts").range(1, 1024));
    v.field("points", points, cfg::doc("points per frame N").range(16, 8192));
    v.field("sampling", sampling, cfg::doc("resampling to N points").one_of({"random", "farthest"}));
    v.field("centering", centering,
            cfg::doc("window centring: points (estimated) or gt_pelvis (leaks ground truth)")
                .one_of({"points", "gt_pelvis"}));
    v.field("drop_fill", drop_fill, cfg::doc("dropped-frame placeholder").one_of({"zeros", "repeat"}));
    v.field("min_visible", min_visible,
            cfg::doc("training windows need at least this fraction of frames with human points (a window "
                     "without points has no centre for its targets); validation and inference keep every window")
                .range(0, 1));
    v.field("augment_yaw", augment_yaw,
            cfg::doc("turn each training window's scene about the sensor's vertical axis by a random yaw per "
                     "epoch (points, joints, root and targets; exact for a spinning LiDAR)"));
    v.field("canonical_azimuth", canonical_azimuth,
            cfg::doc("turn every frame about the sensor's vertical axis so that the subject lies on its +X axis "
                     "(the network sees each subject from the same side; predictions are turned back); "
                     "pre-training turns its frames alike"));
    v.field("augment_mirror", augment_mirror,
            cfg::doc("mirror each training window left-right with probability 1/2 per epoch, about the vertical "
                     "plane through the sensor and the subject (points, joints, rotations and targets; needs "
                     "canonical_azimuth, where that plane is one per window)"));
    v.field("infer_stride", infer_stride, cfg::doc("frames between inference window starts").range(1, 1024));
    v.field("infer_blend", infer_blend,
            cfg::doc("a frame in several inference windows takes the prediction of the one where it is most "
                     "central, or the mean of all, weighted by centrality (rotations: their chordal mean)")
                .one_of({"central", "mean"}));
    v.field("infer_flip", infer_flip,
            cfg::doc("flip test: also predict each window mirrored left-right about the vertical plane through "
                     "the sensor and the subject, mirror that back and average it in (twice the inference cost)"));
    v.field("epochs", epochs, cfg::doc("training epochs").range(1, 100000));
    v.field("batch", batch, cfg::doc("windows per batch (per process)").range(1, 4096));
    v.field("lr", lr, cfg::doc("AdamW learning rate").range(1e-8, 1));
    v.field("weight_decay", weight_decay, cfg::doc("AdamW weight decay").range(0, 1));
    v.field("schedule", schedule, cfg::doc("learning-rate schedule").one_of({"cosine", "constant"}));
    v.field("warmup_steps", warmup_steps, cfg::doc("linear warm-up steps").range(0, 1000000));
    v.field("grad_clip", grad_clip, cfg::doc("gradient norm clip (0 = off)").range(0, 1e6));
    v.field("seed", seed, cfg::doc("initialisation, sampling and shuffling seed"));
    v.field("select_best", select_best,
            cfg::doc("best.pt is the epoch with the lowest validation MPJPE of: pose (the joints of the "
                     "predicted rotations through FK, what evaluation scores by default) or joints (the "
                     "regressed joints)")
                .one_of({"pose", "joints"}));
    v.field("w_motion", w_motion, cfg::doc("weight of L_M").range(0, 1e6));
    v.field("w_theta", w_theta, cfg::doc("weight of L_theta").range(0, 1e6));
    v.field("w_fk", w_fk, cfg::doc("weight of L_FK").range(0, 1e6));
    v.field("theta_loss", theta_loss, cfg::doc("L_theta on").one_of({"rotmat", "axis_angle"}));
    v.field("betas", betas, cfg::doc("shape used for FK in the loss").one_of({"zero", "gt"}));
    // The three loss terms' norms: squared or euclidean.
    const auto norm = [](const char* text) { return cfg::doc(text).one_of({"squared", "euclidean"}); };
    v.field("fk_loss", fk_loss,
            norm("L_FK per joint: squared (the paper's squared distance) or euclidean (the distance, as MPJPE "
                 "scores: it commits to the likelier of two poses the points cannot tell apart)"));
    v.field("motion_loss", motion_loss,
            norm("L_M per anchor and handle (the joint term for the baselines): squared or euclidean, as fk_loss"));
    v.field("theta_norm", theta_norm,
            norm("L_theta per joint: the squared difference of its matrices (or axis-angles) or its distance, "
                 "as fk_loss"));
    v.field("mask_end_handles", mask_end_handles, cfg::doc("drop unused end handles from L_M"));
    v.field("motion_loss_on", motion_loss_on,
            cfg::doc("levels L_M supervises: the aggregated M'_l (whose finest anchors are the joints) or "
                     "the TMT's raw M̂_l")
                .one_of({"refined", "tmt"}));
    v.field("pretrain_epochs", pretrain_epochs, cfg::doc("encoder pre-training epochs").range(1, 100000));
    v.field("pretrain_batch", pretrain_batch, cfg::doc("frames per pre-training batch").range(1, 4096));
    v.field("pretrain_lr", pretrain_lr, cfg::doc("pre-training learning rate").range(1e-8, 1));
    v.field("pretrain_schedule", pretrain_schedule,
            cfg::doc("pre-training learning-rate schedule over all its steps").one_of({"cosine", "constant"}));
  }
};

// The window options of the training (stride = config.stride) or evaluation windows.
WindowOptions window_options(const TrainConfig& config, int stride);
// InputError for combinations a field check cannot see (the level strides against the window).
void validate(const TrainConfig& config);
// The paper's BMLiCap ablations (§12), each one switch away from the method: linear (keyframes),
// dct and bspline (levels as those representations reconstruct the window), no_tad (natural spline
// through the anchors), single_level (L = 1), no_block_mask, no_mma.
const std::vector<std::string>& ablation_names();
// `config` with the ablation `name` applied; InputError for an unknown name.
TrainConfig with_ablation(TrainConfig config, const std::string& name);
// The level chains named by `level_fit`.
CoarseFit level_fit(const TrainConfig& config);

}  // namespace bml::capture
