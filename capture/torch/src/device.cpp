#include <torch/cuda.h>
#include <torch/version.h>

#include <bml/core/error.hpp>
#include <regex>
#include <string>

#include "bml/capture_torch/trainer.hpp"
#include "training_common.hpp"

namespace bml::capture_torch {
namespace {

std::string& default_name() {
  static std::string name = "cpu";
  return name;
}

std::string libtorch_version() {
  return std::to_string(TORCH_VERSION_MAJOR) + "." + std::to_string(TORCH_VERSION_MINOR) + "." +
         std::to_string(TORCH_VERSION_PATCH);
}

}  // namespace

torch::Device resolve_device(const std::string& requested) {
  const std::string& name = requested.empty() ? default_name() : requested;
  static const std::regex form("(cpu|cuda)(:([0-9]{1,4}))?");
  std::smatch m;
  if (!std::regex_match(name, m, form) || (m[1] == "cpu" && m[2].matched))
    throw InputError("--device: '" + name + "' is not cpu, cuda or cuda:N");
  if (m[1] == "cpu") return torch::kCPU;
  if (!torch::cuda::is_available())
    throw InputError("--device " + name + ": no CUDA device (LibTorch " + libtorch_version() +
                     " is built without CUDA, or no GPU is visible)");
  const int index = m[3].matched ? std::stoi(m[3].str()) : 0;
  const auto count = static_cast<int>(torch::cuda::device_count());
  if (index >= count)
    throw InputError("--device " + name + ": this machine has " + std::to_string(count) + " CUDA device" +
                     (count == 1 ? "" : "s"));
  return {torch::kCUDA, static_cast<c10::DeviceIndex>(index)};
}

void check_device(const std::string& name) {
  resolve_device(name.empty() ? std::string("cpu") : name);
}

void set_default_device(const std::string& name) {
  check_device(name);
  default_name() = name.empty() ? "cpu" : name;
}

const std::string& default_device() {
  return default_name();
}

std::string torch_build_info() {
  const bool cuda = torch::cuda::is_available();
  return "LibTorch " + libtorch_version() + ", CUDA " +
         (cuda ? "available (" + std::to_string(torch::cuda::device_count()) + " devices)" : "not available");
}

}  // namespace bml::capture_torch
