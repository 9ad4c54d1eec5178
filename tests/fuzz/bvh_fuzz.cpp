// Fuzzes the BVH parser and, for files it accepts, forward kinematics and
// retargeting. Only InputError may escape.
#include <bml/bodies/bvh.hpp>
#include <bml/bodies/retarget.hpp>
#include <bml/core/error.hpp>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto motion =
        bml::bodies::parse_bvh(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.bvh");
    if (motion.num_frames() > 0 && motion.num_frames() < 2000) {
      (void)motion.pose(0);
      (void)bml::bodies::retarget(motion);
    }
  } catch (const bml::InputError&) {
  }
  return 0;
}
