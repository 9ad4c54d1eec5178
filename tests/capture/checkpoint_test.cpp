#include "bml/capture_torch/checkpoint.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "bml/capture_torch/bmlicap_model.hpp"
#include "bml/capture_torch/stgcn.hpp"
#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace bml::capture_torch {
namespace {

StgcnIk make_model() {
  StgcnOptions o;
  o.features = 8;
  o.channels = {16, 8, 8};
  return StgcnIk(o);
}

// A few AdamW steps so that parameters, batch-norm buffers and optimizer moments are all non-trivial.
void train(StgcnIk& model, torch::optim::AdamW& opt, int steps, uint64_t seed) {
  model->train();
  for (int i = 0; i < steps; ++i) {
    torch::manual_seed(seed + static_cast<uint64_t>(i));
    const auto joints = torch::randn({2, 6, 24, 3});
    const auto feature = torch::randn({2, 6, 8});
    opt.zero_grad();
    model->forward(joints, feature).pow(2).mean().backward();
    opt.step();
  }
}

void expect_same_state(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto pa = a.named_parameters(), pb = b.named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& item : pa) EXPECT_TRUE(torch::equal(item.value(), pb[item.key()])) << item.key();
  const auto ba = a.named_buffers(), bb = b.named_buffers();
  ASSERT_EQ(ba.size(), bb.size());
  for (const auto& item : ba) EXPECT_TRUE(torch::equal(item.value(), bb[item.key()])) << item.key();
}

TEST(Checkpoint, RoundTripIsExactAndTrainingResumesIdentically) {
  at::set_num_threads(2);
  const auto path = test::scratch_dir() / "model.ckpt";
  torch::manual_seed(0);
  StgcnIk a = make_model();
  torch::optim::AdamW opt_a(a->parameters(), torch::optim::AdamWOptions(1e-2));
  train(a, opt_a, 3, 100);
  save_checkpoint(path, *a, &opt_a, {R"({"preset": "test"})", 3, 1});
  ASSERT_TRUE(std::filesystem::exists(path));
  for (const auto& entry : std::filesystem::directory_iterator(path.parent_path())) {
    EXPECT_EQ(entry.path().filename(), "model.ckpt");  // no temp file left behind
  }

  torch::manual_seed(99);
  StgcnIk b = make_model();
  torch::optim::AdamW opt_b(b->parameters(), torch::optim::AdamWOptions(1e-2));
  EXPECT_FALSE(torch::equal(a->named_parameters()["out.weight"], b->named_parameters()["out.weight"]));
  const CheckpointMeta meta = load_checkpoint(path, *b, &opt_b);
  EXPECT_EQ(meta.json, R"({"preset": "test"})");
  EXPECT_EQ(meta.step, 3);
  EXPECT_EQ(meta.epoch, 1);
  expect_same_state(*a, *b);
  // Same moments and step counts: the next steps agree bit for bit.
  train(a, opt_a, 2, 200);
  train(b, opt_b, 2, 200);
  expect_same_state(*a, *b);
  EXPECT_EQ(read_checkpoint_meta(path).step, 3);
}

TEST(Checkpoint, MismatchesAndBadFilesAreInputErrors) {
  const auto dir = test::scratch_dir();
  torch::manual_seed(1);
  StgcnIk a = make_model();
  save_checkpoint(dir / "a.ckpt", *a, nullptr, {});
  StgcnOptions wider;
  wider.features = 8;
  wider.channels = {32, 8, 8};
  StgcnIk other(wider);
  EXPECT_THROW(load_checkpoint(dir / "a.ckpt", *other), InputError);
  torch::optim::AdamW opt(a->parameters());
  EXPECT_THROW(load_checkpoint(dir / "a.ckpt", *a, &opt), InputError);  // no optimizer state stored
  EXPECT_NO_THROW(load_checkpoint(dir / "a.ckpt", *a));
  EXPECT_THROW(load_checkpoint(dir / "missing.ckpt", *a), InputError);
  std::ofstream(dir / "junk.ckpt") << "not an archive";
  EXPECT_THROW(load_checkpoint(dir / "junk.ckpt", *a), InputError);
  // A module with other tensors loads only with strict = false (and then copies nothing).
  torch::nn::Linear head(64, 6);
  EXPECT_THROW(load_checkpoint(dir / "a.ckpt", *head), InputError);
  EXPECT_NO_THROW(load_checkpoint(dir / "a.ckpt", *head, nullptr, /*strict=*/false));
  // A diverged model's NaN weights, and a truncated file, are refused by name.
  {
    torch::NoGradGuard no_grad;
    a->parameters()[0].view(-1).select(0, 0).fill_(std::numeric_limits<float>::quiet_NaN());
  }
  save_checkpoint(dir / "nan.ckpt", *a, nullptr, {});
  StgcnIk fresh = make_model();
  try {
    load_checkpoint(dir / "nan.ckpt", *fresh);
    FAIL() << "NaN weights loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nan.ckpt: parameter '"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("holds NaN or infinite values"), std::string::npos) << e.what();
  }
  // The BMLiCap model's attention mask buffer holds -inf by design and loads.
  BmlicapModel model(BmlicapConfig::tiny());
  save_checkpoint(dir / "mask.ckpt", *model, nullptr, {});
  BmlicapModel back(BmlicapConfig::tiny());
  EXPECT_NO_THROW(load_checkpoint(dir / "mask.ckpt", *back));
  const std::string bytes = read_file(dir / "a.ckpt");
  write_file_atomic(dir / "cut.ckpt", bytes.substr(0, bytes.size() * 2 / 3));
  EXPECT_THROW(load_checkpoint(dir / "cut.ckpt", *fresh), InputError);
}

}  // namespace
}  // namespace bml::capture_torch
