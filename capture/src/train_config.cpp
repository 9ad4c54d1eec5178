#include "bml/capture/train_config.hpp"

namespace bml::capture {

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
  o.seed = c.seed;
  return o;
}

}  // namespace bml::capture
