#pragma once
// Pieces shared by training, inference and pre-training (private to capture_torch).
#include <torch/torch.h>

#include <bml/capture/train_config.hpp>
#include <bml/capture/window_cache.hpp>
#include <chrono>
#include <string>
#include <vector>

#include "bml/capture_torch/bmlicap_model.hpp"
#include "bml/capture_torch/loss.hpp"

namespace bml::capture_torch {

// The device a run names (empty: default_device()), checked against this build and machine.
torch::Device resolve_device(const std::string& name);
double seconds_since(std::chrono::steady_clock::time_point t0);
// The learning rate of step (0-based) of total: base, after a linear warm-up of warmup steps, times
// the cosine decay to 0 over the total when schedule is "cosine" ("constant": no decay).
double scheduled_lr(double base, const std::string& schedule, int warmup, int64_t step, int64_t total);
// Every parameter group's learning rate.
void set_lr(torch::optim::AdamW& opt, double lr);
// Caps every set-abstraction stage's centroids at the points it gets.
void clamp_centroids(PointNet2Options& options, int64_t points);
BmlicapConfig model_config(const capture::TrainConfig& c);
LossOptions loss_options(const capture::TrainConfig& c);
// A copy of the buffer as a tensor on device.
torch::Tensor to_tensor(const capture::FloatTensor& t, torch::Device device = torch::kCPU);

// One batch as tensors: inputs, ground truth and the per-frame evaluation mask (1 = real frame).
struct BatchTensors {
  torch::Tensor points, joints, rotmats, betas, frame_mask;
  std::vector<torch::Tensor> levels;
};
BatchTensors tensors(const capture::Batch& b, torch::Device device = torch::kCPU);

// Root-aligned (joint 0) per-joint distances (..., K) in metres.
torch::Tensor root_aligned_errors(const torch::Tensor& pred, const torch::Tensor& gt);
// Per-frame Procrustes-aligned per-joint distances (..., K), as the evaluation protocol's PA-MPJPE.
torch::Tensor pa_errors(const torch::Tensor& pred, const torch::Tensor& gt);

capture::Split split_of(const std::string& name);
// Keeps freed tensors in the heap (glibc): re-mapping big blocks every step costs page faults.
void keep_freed_memory();

}  // namespace bml::capture_torch
