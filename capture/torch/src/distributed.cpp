#include "bml/capture_torch/distributed.hpp"

// Debian's and PyTorch's LibTorch builds both ship c10d with Gloo; the header hides it unless
// this is defined.
#ifndef USE_C10D_GLOO
#define USE_C10D_GLOO 1
#endif
#include <bml/core/error.hpp>
#include <chrono>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

namespace bml::capture_torch {

struct ProcessGroup::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

ProcessGroup::ProcessGroup(int world_size, int rank, const std::string& master)
    : world_size_(world_size), rank_(rank), impl_(std::make_unique<Impl>()) {
  if (world_size < 1 || rank < 0 || rank >= world_size)
    throw InputError("distributed: rank " + std::to_string(rank) + " is not in a world of " +
                     std::to_string(world_size));
  if (world_size == 1) return;
  const size_t colon = master.rfind(':');
  int port = 0;
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no port");
    port = std::stoi(master.substr(colon + 1));
  } catch (const std::exception&) {
    throw InputError("--master: expected host:port, got '" + master + "'");
  }
  if (port <= 0 || port > 65535) throw InputError("--master: port out of range in '" + master + "'");
  const std::string host = master.substr(0, colon);
  c10d::TCPStoreOptions so;
  so.port = static_cast<uint16_t>(port);
  so.isServer = rank == 0;
  so.numWorkers = world_size;
  so.timeout = std::chrono::milliseconds(120000);
  try {
    impl_->store = c10::make_intrusive<c10d::TCPStore>(host, so);
    auto options = c10d::ProcessGroupGloo::Options::create();
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(host));
    impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, rank, world_size, options);
  } catch (const std::exception& e) {
    throw RuntimeError("distributed: cannot join the group at " + master + ": " + e.what());
  }
}

ProcessGroup::~ProcessGroup() = default;

namespace {

// Runs `op` on one flat host buffer holding every tensor (Gloo reduces host memory), then copies
// the result back into them, on whatever device they live.
template <class Op>
void on_flat_buffer(const std::vector<torch::Tensor>& tensors, Op op) {
  std::vector<torch::Tensor> flat;
  for (const auto& t : tensors) flat.push_back(t.reshape({-1}));
  std::vector<at::Tensor> buffer = {torch::cat(flat).to(torch::kCPU)};
  op(buffer);
  int64_t at = 0;
  for (const auto& t : tensors) {
    const int64_t n = t.numel();
    t.copy_(buffer[0].slice(0, at, at + n).view_as(t));
    at += n;
  }
}

}  // namespace

void ProcessGroup::all_reduce_mean(const std::vector<torch::Tensor>& tensors) {
  if (world_size_ == 1 || tensors.empty()) return;
  on_flat_buffer(tensors, [&](std::vector<at::Tensor>& buffer) {
    impl_->group->allreduce(buffer)->wait();
    buffer[0].div_(world_size_);
  });
}

void ProcessGroup::broadcast(const std::vector<torch::Tensor>& tensors) {
  if (world_size_ == 1 || tensors.empty()) return;
  on_flat_buffer(tensors, [&](std::vector<at::Tensor>& buffer) { impl_->group->broadcast(buffer)->wait(); });
}

void ProcessGroup::barrier() {
  if (world_size_ == 1) return;
  impl_->group->barrier()->wait();
}

}  // namespace bml::capture_torch
