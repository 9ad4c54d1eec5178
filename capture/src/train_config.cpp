#include "bml/capture/train_config.hpp"

#include <bml/core/error.hpp>
#include <string>

namespace bml::capture {

void validate(const TrainConfig& c) {
  const auto& s = c.level_strides;
  for (size_t l = 0; l < s.size(); ++l)
    if (l > 0 && s[l] >= s[l - 1])
      throw InputError("train.level_strides: strides must decrease from the coarsest level to the finest");
  if (s.empty() || s.back() != 1) throw InputError("train.level_strides: the finest level must have stride 1");
  if (c.freeze_encoder && c.encoder.empty())
    throw InputError("train.freeze_encoder: needs train.encoder, the pre-trained checkpoint to keep fixed");
  if (c.augment_yaw && c.freeze_encoder)
    throw InputError(
        "train.augment_yaw: a fixed encoder (train.freeze_encoder) sees each window's points once; turn one off");
  if (c.augment_yaw && c.canonical_azimuth)
    throw InputError("train.augment_yaw: canonical_azimuth turns every window to the same azimuth; turn one off");
  if (c.augment_mirror && !c.canonical_azimuth)
    throw InputError("train.augment_mirror: needs canonical_azimuth, which puts each window's mirror plane at y = 0");
  if (s.front() >= c.window)
    throw InputError("train.level_strides: stride " + std::to_string(s.front()) + " is not below the window of " +
                     std::to_string(c.window) + " frames");
}

const std::vector<std::string>& ablation_names() {
  static const std::vector<std::string> names = {"linear",       "dct",           "bspline", "no_tad",
                                                 "single_level", "no_block_mask", "no_mma"};
  return names;
}

TrainConfig with_ablation(TrainConfig c, const std::string& name) {
  if (name == "linear") {
    c.level_fit = "linear";
  } else if (name == "dct" || name == "bspline") {
    c.level_fit = name;
  } else if (name == "no_tad") {
    c.level_fit = "natural";
  } else if (name == "single_level") {
    c.level_strides = {1};
  } else if (name == "no_block_mask") {
    c.block_mask = false;
  } else if (name == "no_mma") {
    c.mma = false;
  } else {
    throw InputError("ablation '" + name + "' is not one of linear, dct, bspline, no_tad, single_level, no_block_mask, no_mma");
  }
  return c;
}

CoarseFit level_fit(const TrainConfig& c) {
  if (c.level_fit == "natural") return CoarseFit::kNatural;
  if (c.level_fit == "linear") return CoarseFit::kLinear;
  if (c.level_fit == "dct") return CoarseFit::kDct;
  if (c.level_fit == "bspline") return CoarseFit::kBspline;
  return CoarseFit::kTad;
}

WindowOptions window_options(const TrainConfig& c, int stride) {
  WindowOptions o;
  o.frames = c.window;
  o.stride = stride;
  // Evaluation and inference cover every frame: the last window is padded by repetition.
  o.pad_tail = true;
  o.sampling.points = c.points;
  o.sampling.method = c.sampling == "farthest" ? SamplingMethod::kFarthest : SamplingMethod::kRandom;
  o.drop_fill = c.drop_fill == "zeros" ? DropFill::kZeros : DropFill::kRepeatPrevious;
  o.centering = c.centering == "gt_pelvis" ? Centering::kGtPelvis : Centering::kPointsCentroid;
  o.levels.frames = c.window;
  o.levels.handles_as_offsets = c.handles_as_offsets;
  o.levels.strides = c.level_strides;
  o.levels.fit = level_fit(c);
  o.seed = c.seed;
  o.canonical_azimuth = c.canonical_azimuth;
  return o;
}

}  // namespace bml::capture
