// Fuzzes the calibration readers (Ouster JSON, Velodyne YAML, Hesai CSV): the
// first byte picks the format, the rest is the file. Only InputError may escape.
#include <unistd.h>

#include <bml/core/error.hpp>
#include <bml/sensors/calibration.hpp>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* ext[] = {".json", ".yaml", ".csv"};
  const auto path = std::filesystem::temp_directory_path() /
                    ("bml_fuzz_calibration_" + std::to_string(::getpid()) + ext[data[0] % 3]);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    (void)bml::sensors::load_calibration(path);
  } catch (const bml::InputError&) {
  }
  std::filesystem::remove(path);
  return 0;
}
