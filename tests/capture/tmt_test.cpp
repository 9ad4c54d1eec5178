#include "bml/capture_torch/tmt.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bml/capture/levels.hpp"
#include "bml/capture_torch/bmlicap_model.hpp"
#include "bml/core/error.hpp"

namespace bml::capture_torch {
namespace {

std::vector<std::vector<int>> anchors(const capture::LevelBuilder& b) {
  std::vector<std::vector<int>> out;
  for (int l = 0; l < b.levels(); ++l) out.push_back(b.anchor_frames(l));
  return out;
}

capture::LevelBuilder builder(int frames) {
  capture::LevelSchedule s;
  s.frames = frames;
  s.strides = {4, 2, 1};
  return capture::LevelBuilder(s);
}

TEST(Tmt, MaskFollowsTheBlockRule) {
  const std::vector<int64_t> sizes{8, 16, 32};
  const auto lvl = token_levels(32, sizes);
  ASSERT_EQ(lvl.size(0), 88);
  for (bool causal : {false, true}) {
    const auto mask = block_causal_mask(32, sizes, causal);
    ASSERT_EQ(mask.scalar_type(), torch::kFloat);
    ASSERT_EQ(mask.sizes(), (std::vector<int64_t>{88, 88}));
    const auto m = mask.accessor<float, 2>();
    const auto l = lvl.accessor<int64_t, 1>();
    int allowed_count = 0;
    for (int64_t q = 0; q < 88; ++q) {
      bool any = false;
      for (int64_t k = 0; k < 88; ++k) {
        bool allowed = l[q] >= l[k];
        if (causal && l[q] == l[k] && l[q] > 0) allowed = allowed && k <= q;
        ASSERT_EQ(m[q][k], allowed ? 0.0f : -INFINITY) << q << " " << k << " causal " << causal;
        any = any || allowed;
        allowed_count += allowed;
      }
      EXPECT_TRUE(any) << "row " << q << " fully masked";
    }
    // Point tokens see 32 keys; level l sees 32 + all coarser + its own (or a prefix of it).
    const int own = causal ? (8 * 9 + 16 * 17 + 32 * 33) / 2 : 8 * 8 + 16 * 16 + 32 * 32;
    EXPECT_EQ(allowed_count, 32 * 32 + 8 * 32 + 16 * (32 + 8) + 32 * (32 + 24) + own);
  }
}

void check_attention(bool pre_ln, bool causal) {
  torch::manual_seed(1);
  auto o = TmtOptions::tiny();
  o.pre_ln = pre_ln;
  o.mask_same_level_causal = causal;
  o.in_features = 64;
  const auto b = builder(16);
  Tmt tmt(o, 16, anchors(b));
  tmt->eval();
  torch::NoGradGuard no_grad;
  ASSERT_EQ(tmt->token_count(), 44);
  const auto w = tmt->first_layer_attention(torch::randn({2, 16, 64}));
  ASSERT_EQ(w.sizes(), (std::vector<int64_t>{2, 4, 44, 44}));
  const auto masked = torch::isinf(tmt->mask()).expand_as(w);
  EXPECT_EQ(w.masked_select(masked).abs().max().item<float>(), 0.0f);
  EXPECT_GT(w.masked_select(masked.logical_not()).min().item<float>(), 0.0f);
  EXPECT_LT((w.sum(-1) - 1).abs().max().item<float>(), 1e-5f);
}

TEST(Tmt, AttentionOnMaskedKeysIsExactlyZero) {
  at::set_num_threads(2);
  for (bool pre_ln : {false, true}) {
    for (bool causal : {false, true}) {
      SCOPED_TRACE(testing::Message() << "pre_ln " << pre_ln << " causal " << causal);
      check_attention(pre_ln, causal);
    }
  }
}

TEST(Tmt, FinerTokensDoNotReachCoarserOutputs) {
  at::set_num_threads(2);
  for (bool pre_ln : {false, true}) {
    torch::manual_seed(2);
    auto o = TmtOptions::tiny();
    o.pre_ln = pre_ln;
    o.in_features = 32;
    Tmt tmt(o, 16, anchors(builder(16)));
    tmt->eval();
    torch::NoGradGuard no_grad;
    const auto x = torch::randn({2, 16, 32});
    const auto before = tmt->forward(x);
    // Perturb the finest level's queries: levels 1 and 2 must not move, level 3 must.
    tmt->named_parameters()["query_3"].add_(1.0);
    const auto after = tmt->forward(x);
    EXPECT_TRUE(torch::equal(before.levels[0], after.levels[0])) << pre_ln;
    EXPECT_TRUE(torch::equal(before.levels[1], after.levels[1])) << pre_ln;
    EXPECT_TRUE(torch::equal(before.point_tokens, after.point_tokens)) << pre_ln;
    EXPECT_FALSE(torch::allclose(before.levels[2], after.levels[2])) << pre_ln;
  }
}

TEST(Tmt, PresetShapesAndParameterCounts) {
  at::set_num_threads(2);
  const auto b = builder(32);
  for (const char* name : {"tiny", "small", "paper"}) {
    torch::manual_seed(3);
    Tmt tmt(TmtOptions::preset(name), 32, anchors(b));
    EXPECT_EQ(tmt->token_count(), 88);
    tmt->eval();
    torch::NoGradGuard no_grad;
    const auto out = tmt->forward(torch::randn({1, 32, 1024}));
    ASSERT_EQ(out.levels.size(), 3u);
    EXPECT_EQ(out.levels[0].sizes(), (std::vector<int64_t>{1, 8, 24, 9}));
    EXPECT_EQ(out.levels[1].sizes(), (std::vector<int64_t>{1, 16, 24, 9}));
    EXPECT_EQ(out.levels[2].sizes(), (std::vector<int64_t>{1, 32, 24, 9}));
    EXPECT_EQ(out.point_tokens.sizes(), (std::vector<int64_t>{1, 32, TmtOptions::preset(name).d_model}));
    std::cout << "TMT " << name << ": " << parameter_count(*tmt) << " parameters\n";
  }
  EXPECT_THROW(TmtOptions::preset("huge"), InputError);
}

TEST(Tmt, SpanFeaturesAverageEachAnchorsNearestFrames) {
  // Anchors 0, 4, 8 over 10 frames, and one per frame: frames 2 and 6 are in two spans.
  const std::vector<std::vector<int>> a = {{0, 4, 8}, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}};
  const torch::Tensor w = anchor_span_weights(10, a);
  ASSERT_EQ(w.sizes(), (std::vector<int64_t>{13, 10}));
  EXPECT_TRUE(torch::allclose(w.sum(1), torch::ones({13})));
  const auto row = [&](int64_t r) {
    return std::vector<float>(w[r].data_ptr<float>(), w[r].data_ptr<float>() + 10);
  };
  const float a3 = 1 / 3.f, a5 = 1 / 5.f, a4 = 1 / 4.f;
  EXPECT_EQ(row(0), (std::vector<float>{a3, a3, a3, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(row(1), (std::vector<float>{0, 0, a5, a5, a5, a5, a5, 0, 0, 0}));
  EXPECT_EQ(row(2), (std::vector<float>{0, 0, 0, 0, 0, 0, a4, a4, a4, a4}));
  EXPECT_TRUE(torch::equal(w.narrow(0, 3, 10), torch::eye(10)));

  // The option adds one Linear(in_features, d_model) whose output joins the motion tokens: with it
  // zeroed and the other weights copied, the plain model's output again.
  const auto b = builder(16);
  TmtOptions o = TmtOptions::tiny();
  o.in_features = 32;
  o.dropout = 0;
  torch::manual_seed(5);
  Tmt plain(o, 16, anchors(b));
  o.span_features = true;
  torch::manual_seed(5);
  Tmt spans(o, 16, anchors(b));
  EXPECT_EQ(parameter_count(*spans) - parameter_count(*plain), 32 * o.d_model + o.d_model);
  plain->eval();
  spans->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor f = torch::randn({2, 16, 32});
  const auto pp = spans->named_parameters();
  EXPECT_FALSE(torch::allclose(plain->forward(f).levels[2], spans->forward(f).levels[2]));
  for (const auto& item : pp)
    if (item.key().rfind("span_proj", 0) == 0) item.value().zero_();
  const auto named = plain->named_parameters();
  for (const auto& item : pp)
    if (item.key().rfind("span_proj", 0) != 0) item.value().copy_(named[item.key()]);
  EXPECT_TRUE(torch::allclose(plain->forward(f).levels[2], spans->forward(f).levels[2], 1e-5, 1e-6));
}

TEST(Tmt, SinusoidalEncodingAndGradients) {
  const auto pe = sinusoidal_encoding(torch::tensor({0.0, 3.0}), 8);
  EXPECT_FLOAT_EQ(pe[0][0].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(pe[0][1].item<float>(), 1.0f);
  EXPECT_NEAR(pe[1][0].item<float>(), std::sin(3.0), 1e-6);
  EXPECT_NEAR(pe[1][3].item<float>(), std::cos(3.0 / std::pow(10000.0, 2.0 / 8.0)), 1e-6);
  torch::manual_seed(4);
  auto o = TmtOptions::tiny();
  o.in_features = 16;
  Tmt tmt(o, 8, std::vector<std::vector<int>>{{0, 4, 7}, {0, 1, 2, 3, 4, 5, 6, 7}});
  auto x = torch::randn({2, 8, 16}, torch::requires_grad());
  const auto out = tmt->forward(x);
  (out.levels[0].sum() + out.levels[1].pow(2).sum()).backward();
  EXPECT_GT(x.grad().abs().sum().item<double>(), 0.0);
  for (const auto& p : tmt->named_parameters()) ASSERT_TRUE(p.value().grad().defined()) << p.key();
  EXPECT_THROW(tmt->forward(torch::randn({2, 7, 16})), InputError);
}

}  // namespace
}  // namespace bml::capture_torch
