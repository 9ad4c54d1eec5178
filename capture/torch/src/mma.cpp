#include "bml/capture_torch/mma.hpp"

#include <string>
#include <utility>

#include "bml/core/error.hpp"

namespace bml::capture_torch {

namespace nn = torch::nn;

MmaImpl::MmaImpl(const capture::LevelBuilder& levels, MmaOptions options) : options_(std::move(options)) {
  const auto& strides = levels.schedule().strides;
  if (strides.empty() || strides.back() != 1) throw InputError("Mma: the finest level must have stride 1");
  for (int l = 0; l < levels.levels(); ++l) sizes_.push_back(static_cast<int64_t>(levels.knots(l).size()));
  const int64_t width = options_.joints * 9;
  for (int l = 0; l + 1 < levels.levels(); ++l) {
    const std::string id = std::to_string(l + 1);
    // W is kept in double so that a double MMA is exact; a float input gets a float copy per call.
    resample_.push_back(
        register_module("resample_" + id, Resample(levels.resample_to_next(l), torch::kDouble)));
    mlps_.push_back(
        register_module("mlp_" + id, nn::Sequential(nn::Linear(2 * width, options_.hidden), nn::GELU(),
                                                    nn::Linear(options_.hidden, width))));
  }
}

MmaOutput MmaImpl::forward(const std::vector<torch::Tensor>& levels) {
  if (levels.size() != sizes_.size()) {
    throw InputError("Mma: expected " + std::to_string(sizes_.size()) + " levels, got " +
                     std::to_string(levels.size()));
  }
  for (size_t l = 0; l < levels.size(); ++l) {
    const auto& x = levels[l];
    if (x.dim() != 4 || x.size(1) != sizes_[l] || x.size(2) != options_.joints || x.size(3) != 9) {
      throw InputError("Mma: level " + std::to_string(l + 1) + " must be (B, " + std::to_string(sizes_[l]) +
                       ", " + std::to_string(options_.joints) + ", 9)");
    }
  }
  MmaOutput out;
  out.refined.push_back(levels[0]);
  for (size_t l = 0; l + 1 < levels.size(); ++l) {
    const auto& prev = out.refined.back();
    auto r = options_.handles_as_offsets ? points_to_offsets(resample_[l]->forward(offsets_to_points(prev)))
                                         : resample_[l]->forward(prev);
    const auto& pred = levels[l + 1];
    const int64_t b = pred.size(0), m = pred.size(1);
    auto delta = mlps_[l]->forward(torch::cat({r, pred}, -1).reshape({b, m, -1}));
    const auto& base = options_.residual == MmaResidual::kPrediction ? pred : r;
    out.refined.push_back(base + delta.reshape(pred.sizes()));
    out.resampled.push_back(r);
  }
  out.joints = out.refined.back().narrow(-1, 0, 3);
  return out;
}

}  // namespace bml::capture_torch
