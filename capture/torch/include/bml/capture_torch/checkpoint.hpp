#pragma once
// Checkpoints: a module's named parameters and buffers, optionally an optimizer's state, and a
// metadata blob in one torch::serialize archive, written to a temp file and renamed into place.
// Weights are stored as CPU tensors, so a checkpoint made on one device loads on any other.
#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <string>

namespace bml::capture_torch {

struct CheckpointMeta {
  std::string json = "{}";  // free-form (config, data version ...)
  int64_t step = 0;
  int64_t epoch = 0;
};

void save_checkpoint(const std::filesystem::path& path, const torch::nn::Module& module,
                     const torch::optim::Optimizer* optimizer, const CheckpointMeta& meta);

// Copies the stored values into the module's existing tensors (shapes must match; with `strict`
// the names must match exactly) and loads the optimizer state if both are present. InputError
// names the file on any mismatch or unreadable archive. The optimizer state is placed on `device`,
// which must be the device of the module's parameters.
CheckpointMeta load_checkpoint(const std::filesystem::path& path, torch::nn::Module& module,
                               torch::optim::Optimizer* optimizer = nullptr, bool strict = true,
                               torch::Device device = torch::kCPU);

// The metadata alone.
CheckpointMeta read_checkpoint_meta(const std::filesystem::path& path);

}  // namespace bml::capture_torch
