// Fuzzes the .npy parser and its conversions. Only InputError may escape.
#include <bml/core/error.hpp>
#include <bml/core/npy.hpp>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const bml::npy::Array a =
        bml::npy::parse_npy(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.npy");
    if (a.size() < (1u << 20)) {
      (void)a.as_double(bml::npy::Finite::kAllow);
      (void)a.as_int64();
      (void)bml::npy::parse_npy(bml::npy::to_npy_bytes(a), "roundtrip.npy");
    }
  } catch (const bml::InputError&) {
  }
  return 0;
}
