#pragma once
// TMT, the Time-scale Motion Transformer (method doc §7): T point tokens followed by one motion
// token per (level, anchor), levels coarse first, under a block-wise causal float mask; a shared
// head maps each motion token to the K x 9 Bézier parameters of its anchor.
#include <torch/torch.h>

#include <string>
#include <utility>
#include <vector>

namespace bml::capture_torch {

struct TmtOptions {
  int64_t d_model = 512;
  int64_t heads = 16;
  int64_t layers = 12;
  int64_t ffn = 2048;
  double dropout = 0.1;
  int64_t in_features = 1024;  // per-frame PointNet++ feature
  int64_t joints = 24;
  bool block_mask = true;               // false: full attention (the ablation)
  bool mask_same_level_causal = false;  // also idx_k <= idx_q within a motion level
  bool pre_ln = false;                  // custom pre-LN layers instead of torch's post-LN ones
  // Motion tokens also carry Linear(mean of the frame features over their anchor's span).
  bool span_features = false;

  static TmtOptions tiny();   // 2 layers, d 128, 4 heads, ffn 256
  static TmtOptions small();  // 4 layers, d 256, 8 heads, ffn 1024
  static TmtOptions paper();  // 12 layers, d 512, 16 heads, ffn 2048
  // "tiny", "small" or "paper"; InputError otherwise.
  static TmtOptions preset(const std::string& name);
};

// Block id per token (int64): 0 for the point tokens, l = 1..L for motion level l (1 = coarsest).
torch::Tensor token_levels(int64_t point_tokens, const std::vector<int64_t>& level_sizes);
// Float (S, S) mask, 0 where query q may attend key k and -inf elsewhere:
// allowed(q, k) = lvl_q >= lvl_k, plus idx_k <= idx_q inside a motion level if same_level_causal.
torch::Tensor block_causal_mask(int64_t point_tokens, const std::vector<int64_t>& level_sizes,
                                bool same_level_causal = false);
// Row-stochastic (sum of level sizes, frames) matrix: each motion token's row averages the frames
// of its anchor's span, the frames no other anchor of its level is nearer to (a frame equally
// near two anchors is in both spans).
torch::Tensor anchor_span_weights(int64_t frames, const std::vector<std::vector<int>>& anchor_frames);
// Sinusoidal encoding of (real-valued) positions (N,) -> (N, dim), sin on even and cos on odd channels.
torch::Tensor sinusoidal_encoding(const torch::Tensor& positions, int64_t dim);

// A pre-LN encoder layer on (S, B, E): x + Drop(MHA(LN(x))), then x + Drop(FFN(LN(x))), GELU FFN.
class PreLnEncoderLayerImpl : public torch::nn::Module {
 public:
  PreLnEncoderLayerImpl(int64_t d_model, int64_t heads, int64_t ffn, double dropout);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask);
  // Attention weights (B, H, S, S) of this layer for input x (before dropout).
  torch::Tensor attention(const torch::Tensor& x, const torch::Tensor& mask);

 private:
  // Returns the attended values (S, B, E) and the weights (B, H, S, S).
  std::pair<torch::Tensor, torch::Tensor> attend(const torch::Tensor& x, const torch::Tensor& mask);
  int64_t heads_;
  torch::nn::LayerNorm norm1_{nullptr}, norm2_{nullptr};
  torch::nn::Linear qkv_{nullptr}, out_{nullptr}, ff1_{nullptr}, ff2_{nullptr};
  torch::nn::Dropout drop_{nullptr}, attn_drop_{nullptr};
};
TORCH_MODULE(PreLnEncoderLayer);

struct TmtOutput {
  std::vector<torch::Tensor> levels;  // M̂_l, (B, M_l, K, 9), coarse first
  torch::Tensor point_tokens;         // encoded point tokens (B, T, d_model)
};

class TmtImpl : public torch::nn::Module {
 public:
  // anchor_frames[l]: the anchor frame of every token of level l (coarse first), all < frames.
  TmtImpl(TmtOptions options, int64_t frames, std::vector<std::vector<int>> anchor_frames);
  // features (B, T, in_features); `extra` (B, T, d_model), if defined, is added to the point tokens.
  TmtOutput forward(const torch::Tensor& features, const torch::Tensor& extra = {});
  // Attention weights (B, H, S, S) of the first layer as computed inside it (call in eval mode:
  // torch's post-LN layer returns them after attention dropout in training).
  torch::Tensor first_layer_attention(const torch::Tensor& features, const torch::Tensor& extra = {});

  const torch::Tensor& mask() const { return mask_; }
  int64_t token_count() const { return mask_.size(0); }
  const std::vector<int64_t>& level_sizes() const { return sizes_; }
  const TmtOptions& options() const { return options_; }

 private:
  torch::Tensor embed(const torch::Tensor& features, const torch::Tensor& extra);  // (S, B, E)
  TmtOptions options_;
  int64_t frames_;
  std::vector<int64_t> sizes_;
  torch::Tensor mask_, point_pe_, motion_pe_, span_weights_;
  torch::nn::Linear point_proj_{nullptr}, span_proj_{nullptr};
  std::vector<torch::Tensor> queries_;
  torch::Tensor level_embedding_;
  torch::nn::TransformerEncoder post_ln_{nullptr};
  std::vector<PreLnEncoderLayer> pre_ln_;
  torch::nn::LayerNorm final_norm_{nullptr};
  torch::nn::Sequential head_{nullptr};
};
TORCH_MODULE(Tmt);

}  // namespace bml::capture_torch
