#include <gtest/gtest.h>
#include <torch/cuda.h>

#include <string>

#include "bml/capture_torch/trainer.hpp"
#include "bml/core/error.hpp"

namespace bml::capture_torch {
namespace {

TEST(Device, NamesOtherThanCpuCudaAndCudaNAreInputErrors) {
  EXPECT_NO_THROW(check_device("cpu"));
  EXPECT_NO_THROW(check_device(""));
  for (const char* bad : {"gpu", "CPU", "cuda:", "cuda:x", "cpu:0", "cuda:-1", " cuda", "mps", "cuda:0:1"}) {
    EXPECT_THROW(check_device(bad), InputError) << bad;
  }
  try {
    check_device("gpu");
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--device: 'gpu' is not cpu, cuda or cuda:N");
  }
}

TEST(Device, CudaIsAcceptedExactlyWhenThisBuildAndMachineHaveIt) {
  const bool cuda = torch::cuda::is_available();
  const auto count = cuda ? static_cast<int>(torch::cuda::device_count()) : 0;
  if (cuda) {
    EXPECT_NO_THROW(check_device("cuda"));
    EXPECT_NO_THROW(check_device("cuda:" + std::to_string(count - 1)));
  } else {
    EXPECT_THROW(check_device("cuda"), InputError);
    EXPECT_THROW(check_device("cuda:0"), InputError);
  }
  // One past the last device never exists.
  EXPECT_THROW(check_device("cuda:" + std::to_string(count)), InputError);
  EXPECT_NE(torch_build_info().find(cuda ? "CUDA available" : "CUDA not available"), std::string::npos)
      << torch_build_info();
}

TEST(Device, DefaultChangesOnlyToAValidDevice) {
  EXPECT_EQ(default_device(), "cpu");
  EXPECT_THROW(set_default_device("gpu"), InputError);
  EXPECT_EQ(default_device(), "cpu");
  set_default_device("cpu");
  EXPECT_EQ(default_device(), "cpu");
  if (!torch::cuda::is_available()) {
    EXPECT_THROW(set_default_device("cuda"), InputError);
    EXPECT_EQ(default_device(), "cpu");
  }
}

}  // namespace
}  // namespace bml::capture_torch
