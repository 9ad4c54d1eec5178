#pragma once
// Data-parallel training over LibTorch's c10d ProcessGroupGloo (CPU, TCP rendezvous at rank 0's
// store). A world of one process needs no network and does nothing.
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

namespace bml::capture_torch {

class ProcessGroup {
 public:
  // `master` is "host:port" of the store that rank 0 serves; every rank connects to it.
  ProcessGroup(int world_size, int rank, const std::string& master);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int world_size() const { return world_size_; }
  int rank() const { return rank_; }
  // Averages the tensors over all ranks, in place (one flattened all-reduce).
  void all_reduce_mean(const std::vector<torch::Tensor>& tensors);
  // Copies rank 0's values into every rank's tensors, in place.
  void broadcast(const std::vector<torch::Tensor>& tensors);
  void barrier();

 private:
  struct Impl;
  int world_size_, rank_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bml::capture_torch
