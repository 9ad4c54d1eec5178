// Fuzzes the YAML config reader: parse, an override taken from the first line,
// and binding to the sensor section's schema. Only InputError may escape.
#include <bml/core/config.hpp>
#include <bml/core/error.hpp>
#include <bml/sensors/sensor_spec.hpp>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    bml::cfg::Node root = bml::cfg::parse(text, "fuzz.yaml");
    const size_t nl = text.find('\n');
    if (nl != std::string::npos && text.find('=') < nl) bml::cfg::apply_override(root, text.substr(0, nl));
    bml::sensors::SensorSpec spec;
    bml::cfg::read(root, spec);
    (void)bml::cfg::to_yaml(bml::cfg::write(spec));
  } catch (const bml::InputError&) {
  }
  return 0;
}
