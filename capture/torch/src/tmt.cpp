#include "bml/capture_torch/tmt.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>

#include "bml/core/error.hpp"

namespace bml::capture_torch {

namespace nn = torch::nn;

TmtOptions TmtOptions::tiny() {
  TmtOptions o;
  o.layers = 2;
  o.d_model = 128;
  o.heads = 4;
  o.ffn = 256;
  return o;
}

TmtOptions TmtOptions::small() {
  TmtOptions o;
  o.layers = 4;
  o.d_model = 256;
  o.heads = 8;
  o.ffn = 1024;
  return o;
}

TmtOptions TmtOptions::paper() {
  return TmtOptions{};
}

TmtOptions TmtOptions::preset(const std::string& name) {
  if (name == "tiny") return tiny();
  if (name == "small") return small();
  if (name == "paper") return paper();
  throw InputError("TMT preset '" + name + "' is not one of tiny, small, paper");
}

torch::Tensor token_levels(int64_t point_tokens, const std::vector<int64_t>& level_sizes) {
  std::vector<torch::Tensor> parts{torch::zeros({point_tokens}, torch::kLong)};
  for (size_t l = 0; l < level_sizes.size(); ++l) {
    parts.push_back(torch::full({level_sizes[l]}, static_cast<int64_t>(l + 1), torch::kLong));
  }
  return torch::cat(parts);
}

torch::Tensor block_causal_mask(int64_t point_tokens, const std::vector<int64_t>& level_sizes,
                                bool same_level_causal) {
  const auto lvl = token_levels(point_tokens, level_sizes);
  auto allowed = lvl.unsqueeze(1) >= lvl.unsqueeze(0);
  if (same_level_causal) {
    const auto pos = torch::arange(lvl.size(0), torch::kLong);
    const auto same_motion = (lvl.unsqueeze(1) == lvl.unsqueeze(0)) & (lvl.unsqueeze(1) > 0);
    const auto later = pos.unsqueeze(0) > pos.unsqueeze(1);  // key after query
    allowed = allowed & (same_motion & later).logical_not();
  }
  return torch::zeros({lvl.size(0), lvl.size(0)})
      .masked_fill(allowed.logical_not(), -std::numeric_limits<float>::infinity());
}

torch::Tensor sinusoidal_encoding(const torch::Tensor& positions, int64_t dim) {
  if (dim < 2 || dim % 2 != 0) throw InputError("sinusoidal_encoding: dim must be even and >= 2");
  const auto pos = positions.to(torch::kDouble).reshape({-1, 1});
  const auto i = torch::arange(0, dim, 2, torch::kDouble);
  const auto angle = pos * torch::exp(i * (-std::log(10000.0) / static_cast<double>(dim)));
  auto pe = torch::stack({torch::sin(angle), torch::cos(angle)}, 2).reshape({pos.size(0), dim});
  return pe.to(torch::kFloat);
}

PreLnEncoderLayerImpl::PreLnEncoderLayerImpl(int64_t d_model, int64_t heads, int64_t ffn, double dropout)
    : heads_(heads) {
  if (d_model % heads != 0) throw InputError("PreLnEncoderLayer: d_model must be divisible by heads");
  norm1_ = register_module("norm1", nn::LayerNorm(nn::LayerNormOptions({d_model})));
  norm2_ = register_module("norm2", nn::LayerNorm(nn::LayerNormOptions({d_model})));
  qkv_ = register_module("qkv", nn::Linear(d_model, 3 * d_model));
  out_ = register_module("out", nn::Linear(d_model, d_model));
  ff1_ = register_module("ff1", nn::Linear(d_model, ffn));
  ff2_ = register_module("ff2", nn::Linear(ffn, d_model));
  drop_ = register_module("drop", nn::Dropout(dropout));
  attn_drop_ = register_module("attn_drop", nn::Dropout(dropout));
}

std::pair<torch::Tensor, torch::Tensor> PreLnEncoderLayerImpl::attend(const torch::Tensor& x,
                                                                      const torch::Tensor& mask) {
  const int64_t s = x.size(0), b = x.size(1), e = x.size(2), dh = e / heads_;
  // (S, B, 3E) -> 3 x (B, H, S, dh)
  auto qkv = qkv_->forward(x).view({s, b, 3, heads_, dh}).permute({2, 1, 3, 0, 4});
  auto q = qkv[0], k = qkv[1], v = qkv[2];
  auto scores = torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(static_cast<double>(dh));
  if (mask.defined()) scores = scores + mask.to(scores.dtype());
  auto weights = torch::softmax(scores, -1);
  auto y = torch::matmul(attn_drop_->forward(weights), v);  // (B, H, S, dh)
  y = y.permute({2, 0, 1, 3}).reshape({s, b, e});
  return {out_->forward(y), weights};
}

torch::Tensor PreLnEncoderLayerImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
  auto h = x + drop_->forward(attend(norm1_->forward(x), mask).first);
  auto f = ff2_->forward(drop_->forward(torch::gelu(ff1_->forward(norm2_->forward(h)))));
  return h + drop_->forward(f);
}

torch::Tensor PreLnEncoderLayerImpl::attention(const torch::Tensor& x, const torch::Tensor& mask) {
  return attend(norm1_->forward(x), mask).second;
}

torch::Tensor anchor_span_weights(int64_t frames, const std::vector<std::vector<int>>& anchor_frames) {
  int64_t tokens = 0;
  for (const auto& level : anchor_frames) tokens += static_cast<int64_t>(level.size());
  auto w = torch::zeros({tokens, frames});
  auto acc = w.accessor<float, 2>();
  int64_t row = 0;
  for (const auto& level : anchor_frames) {
    // Each frame goes to its nearest anchors of the level.
    for (int64_t t = 0; t < frames; ++t) {
      int64_t best = std::numeric_limits<int64_t>::max();
      for (int a : level) best = std::min(best, std::abs(t - a));
      for (size_t i = 0; i < level.size(); ++i)
        if (std::abs(t - level[i]) == best) acc[row + static_cast<int64_t>(i)][t] = 1.0f;
    }
    row += static_cast<int64_t>(level.size());
  }
  return w / w.sum(1, true).clamp_min(1.0f);
}

TmtImpl::TmtImpl(TmtOptions options, int64_t frames, std::vector<std::vector<int>> anchor_frames)
    : options_(std::move(options)), frames_(frames) {
  const auto& o = options_;
  if (frames < 1 || anchor_frames.empty() || o.layers < 1) {
    throw InputError("Tmt: needs frames >= 1, at least one level and one layer");
  }
  if (o.d_model % o.heads != 0 || o.d_model % 2 != 0) {
    throw InputError("Tmt: d_model must be even and divisible by heads");
  }
  std::vector<double> times;
  for (const auto& level : anchor_frames) {
    if (level.empty()) throw InputError("Tmt: a level without anchors");
    for (int t : level) {
      if (t < 0 || t >= frames) throw InputError("Tmt: anchor frame " + std::to_string(t) + " out of range");
      times.push_back(t);
    }
    sizes_.push_back(static_cast<int64_t>(level.size()));
  }
  // Without the block mask (the ablation) every token attends to every other one.
  const int64_t tokens = frames + static_cast<int64_t>(times.size());
  mask_ = register_buffer("mask", o.block_mask ? block_causal_mask(frames, sizes_, o.mask_same_level_causal)
                                               : torch::zeros({tokens, tokens}));
  point_pe_ = register_buffer("point_pe", sinusoidal_encoding(torch::arange(frames), o.d_model));
  motion_pe_ = register_buffer(
      "motion_pe",
      sinusoidal_encoding(
          torch::from_blob(times.data(), {static_cast<int64_t>(times.size())}, torch::kDouble), o.d_model));
  point_proj_ = register_module("point_proj", nn::Linear(o.in_features, o.d_model));
  if (o.span_features) {
    span_weights_ = register_buffer("span_weights", anchor_span_weights(frames, anchor_frames));
    span_proj_ = register_module("span_proj", nn::Linear(o.in_features, o.d_model));
  }
  for (size_t l = 0; l < sizes_.size(); ++l) {
    queries_.push_back(
        register_parameter("query_" + std::to_string(l + 1), torch::randn({sizes_[l], o.d_model}) * 0.02));
  }
  level_embedding_ = register_parameter(
      "level_embedding", torch::randn({static_cast<int64_t>(sizes_.size()), o.d_model}) * 0.02);
  if (o.pre_ln) {
    for (int64_t i = 0; i < o.layers; ++i) {
      pre_ln_.push_back(register_module("layer_" + std::to_string(i),
                                        PreLnEncoderLayer(o.d_model, o.heads, o.ffn, o.dropout)));
    }
    final_norm_ = register_module("final_norm", nn::LayerNorm(nn::LayerNormOptions({o.d_model})));
  } else {
    auto layer = nn::TransformerEncoderLayerOptions(o.d_model, o.heads)
                     .dim_feedforward(o.ffn)
                     .dropout(o.dropout)
                     .activation(torch::kGELU);
    post_ln_ =
        register_module("encoder", nn::TransformerEncoder(nn::TransformerEncoderOptions(layer, o.layers)));
  }
  head_ = register_module("head", nn::Sequential(nn::Linear(o.d_model, o.d_model), nn::GELU(),
                                                 nn::Linear(o.d_model, o.joints * 9)));
}

torch::Tensor TmtImpl::embed(const torch::Tensor& features, const torch::Tensor& extra) {
  if (features.dim() != 3 || features.size(1) != frames_ || features.size(2) != options_.in_features) {
    throw InputError("Tmt: features must be (B, " + std::to_string(frames_) + ", " +
                     std::to_string(options_.in_features) + ")");
  }
  const int64_t b = features.size(0);
  auto points = point_proj_->forward(features) + point_pe_;
  if (extra.defined()) {
    if (extra.sizes() != points.sizes()) throw InputError("Tmt: extra point tokens must be (B, T, d_model)");
    points = points + extra;
  }
  std::vector<torch::Tensor> tokens{points.transpose(0, 1)};
  // (M, B, E) per level from the projected frame features averaged over the anchors' spans.
  torch::Tensor spans;
  if (options_.span_features)
    spans = torch::matmul(span_weights_, span_proj_->forward(features)).transpose(0, 1);
  int64_t offset = 0;
  for (size_t l = 0; l < sizes_.size(); ++l) {
    auto m =
        queries_[l] + motion_pe_.narrow(0, offset, sizes_[l]) + level_embedding_[static_cast<int64_t>(l)];
    auto level = m.unsqueeze(1).expand({sizes_[l], b, options_.d_model});
    tokens.push_back(spans.defined() ? level + spans.narrow(0, offset, sizes_[l]) : level);
    offset += sizes_[l];
  }
  return torch::cat(tokens, 0);
}

TmtOutput TmtImpl::forward(const torch::Tensor& features, const torch::Tensor& extra) {
  auto x = embed(features, extra);
  if (options_.pre_ln) {
    for (auto& layer : pre_ln_) x = layer->forward(x, mask_);
    x = final_norm_->forward(x);
  } else {
    x = post_ln_->forward(x, mask_.to(x.dtype()));
  }
  const int64_t b = features.size(0);
  auto motion = head_->forward(x.narrow(0, frames_, x.size(0) - frames_).transpose(0, 1));
  TmtOutput out;
  int64_t offset = 0;
  for (int64_t m : sizes_) {
    out.levels.push_back(motion.narrow(1, offset, m).reshape({b, m, options_.joints, 9}));
    offset += m;
  }
  out.point_tokens = x.narrow(0, 0, frames_).transpose(0, 1);
  return out;
}

torch::Tensor TmtImpl::first_layer_attention(const torch::Tensor& features, const torch::Tensor& extra) {
  auto x = embed(features, extra);
  if (options_.pre_ln) return pre_ln_.front()->attention(x, mask_);
  auto layer = post_ln_->layers->ptr<nn::TransformerEncoderLayerImpl>(0);
  return std::get<1>(layer->self_attn->forward(x, x, x, {}, true, mask_.to(x.dtype()), false));
}

}  // namespace bml::capture_torch
