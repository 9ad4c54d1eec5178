#pragma once
// Noise and artefacts of a LiDAR return, each stage configurable and switchable.
//
// Order (per ray): angular jitter (before the cast) -> footprint sub-rays -> echo formation
// (energy-weighted range, mixed pixels) -> return selection -> per-beam bias -> range noise
// -> detection (SNR and incidence) -> random dropout -> quantisation -> min/max range.
// Randomness comes from bml::Stream keyed by (seed, frame, ray index): results do not depend
// on threads or on the order rays are processed.
#include <Eigen/Core>
#include <bml/core/config.hpp>
#include <bml/core/rng.hpp>
#include <bml/sensors/sensor_model.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace bml::sensors {

struct NoiseConfig {
  bool enabled = true;
  // Per-beam constant range bias b ~ N(0, sigma^2), drawn once per sensor instance (seed).
  bool bias = true;
  double bias_sigma_m = 0.005;
  // Range noise: "linear" sigma = sigma0 + k*d, or "snr" sigma = ref * (snr_ref / snr)^exponent.
  bool range_noise = true;
  std::string range_model = "linear";
  double sigma0_m = 0.01;
  double sigma_per_m = 0.0002;
  double snr_sigma_ref_m = 0.015;
  double snr_ref = 250.0;
  double snr_exponent = 0.7;
  double max_sigma_m = 0.5;
  // Angular jitter of the ray direction before the cast (per axis).
  bool angular_jitter = true;
  double jitter_sigma_deg = 0.01;
  // Detection probability logistic(ln(snr / threshold) / width), zero beyond max incidence.
  bool detection = true;
  double snr_threshold = 10.0;
  double detection_width = 0.3;
  double max_incidence_deg = 88.0;
  // Random dropout with a fixed probability.
  bool dropout = false;
  double dropout_probability = 0.0;
  // Beam divergence: sub-rays across the footprint (1 + 6 * rings) and echo formation.
  bool footprint = false;
  int footprint_rings = 1;
  double echo_separation_m = 0.3;
  // "strongest", "first", "last" or "dual" (strongest and last).
  std::string return_mode = "strongest";
  // Intensity rho*cos(theta)/R^2 * exp(-2*a*R); a = 0 disables atmospheric loss.
  double atmospheric_loss_per_m = 0.0;
  // Range quantisation with the sensor's quantum.
  bool quantisation = true;
  // Drop returns outside the sensor's [min, max] range.
  bool range_limits = true;

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled, cfg::doc("master switch; false gives clean ranges"));
    v.field("bias", bias, cfg::doc("per-beam static range bias"));
    v.field("bias_sigma_m", bias_sigma_m, cfg::doc("sigma of the per-beam bias").in("m").at_least(0));
    v.field("range_noise", range_noise, cfg::doc("Gaussian range noise along the ray"));
    v.field("range_model", range_model, cfg::doc("range sigma model").one_of({"linear", "snr"}));
    v.field("sigma0_m", sigma0_m, cfg::doc("linear model: sigma at 0 m").in("m").at_least(0));
    v.field("sigma_per_m", sigma_per_m, cfg::doc("linear model: sigma growth per metre").at_least(0));
    v.field("snr_sigma_ref_m", snr_sigma_ref_m, cfg::doc("snr model: sigma at snr_ref").in("m").at_least(0));
    v.field("snr_ref", snr_ref, cfg::doc("snr model: reference SNR").above(0));
    v.field("snr_exponent", snr_exponent, cfg::doc("snr model: exponent").range(0, 2));
    v.field("max_sigma_m", max_sigma_m, cfg::doc("upper bound of sigma").in("m").above(0));
    v.field("angular_jitter", angular_jitter, cfg::doc("direction jitter before the cast"));
    v.field("jitter_sigma_deg", jitter_sigma_deg, cfg::doc("jitter sigma per axis").in("deg").at_least(0));
    v.field("detection", detection, cfg::doc("SNR and incidence dependent detection"));
    v.field("snr_threshold", snr_threshold, cfg::doc("SNR with 50 % detection").above(0));
    v.field("detection_width", detection_width, cfg::doc("logistic width in ln(SNR)").above(0));
    v.field("max_incidence_deg", max_incidence_deg,
            cfg::doc("no return beyond this incidence").in("deg").range(0, 90));
    v.field("dropout", dropout, cfg::doc("random dropout"));
    v.field("dropout_probability", dropout_probability, cfg::doc("dropout probability").range(0, 1));
    v.field("footprint", footprint, cfg::doc("beam divergence sub-rays, mixed pixels, multi-echo"));
    v.field("footprint_rings", footprint_rings, cfg::doc("sub-ray rings (1 + 6*rings sub-rays)").range(1, 4));
    v.field("echo_separation_m", echo_separation_m,
            cfg::doc("sub-hits closer than this merge into one echo").in("m").above(0));
    v.field("return_mode", return_mode,
            cfg::doc("returns kept").one_of({"strongest", "first", "last", "dual"}));
    v.field("atmospheric_loss_per_m", atmospheric_loss_per_m,
            cfg::doc("extinction a in exp(-2aR)").in("1/m").at_least(0));
    v.field("quantisation", quantisation, cfg::doc("round ranges to the sensor's quantum"));
    v.field("range_limits", range_limits, cfg::doc("drop returns outside the sensor's range"));
  }

  // Every stage off: clean ranges, every hit kept.
  static NoiseConfig clean();
};

// One sub-ray of a beam footprint: angular offset (rad) and Gaussian weight (sum = 1).
struct FootprintSample {
  float offset_h = 0.0f;
  float offset_v = 0.0f;
  float weight = 1.0f;
};

// A surface hit as the noise model sees it.
struct SurfaceSample {
  float range_m = 0.0f;        // from the beam origin
  float cos_incidence = 1.0f;  // |cos| between ray and normal
  float reflectivity = 0.5f;
  float weight = 1.0f;     // footprint weight
  uint32_t sub_index = 0;  // which sub-ray (to pick labels)
};

// One formed echo before noise.
struct Echo {
  double range_m = 0.0;  // energy-weighted mean range
  double energy = 0.0;   // sum of weight * rho * cos / R^2 * exp(-2aR)
  double cos_incidence = 1.0;
  double reflectivity = 0.0;
  uint32_t dominant_sub = 0;  // sub-ray with most energy in the echo
};

// A return after noise (kept = false when it was not detected).
struct NoisyReturn {
  bool kept = false;
  double range_m = 0.0;
  double clean_range_m = 0.0;
  double intensity = 0.0;
  double snr = 0.0;
};

// The random streams of one frame; make once per frame with NoiseModel::draws().
struct NoiseDraws {
  Stream jitter;
  Stream ret;
};

class NoiseModel {
 public:
  NoiseModel(const NoiseConfig& config, const SensorModel& model, uint64_t seed);

  const NoiseConfig& config() const { return config_; }
  bool footprint_enabled() const { return config_.enabled && config_.footprint; }
  const std::vector<FootprintSample>& footprint(int beam) const { return footprints_[beam]; }
  int max_returns() const;
  // Upper bound of the angle between a nominal beam and any ray cast for it (jitter + footprint).
  double max_direction_error_rad() const;

  NoiseDraws draws(uint64_t frame) const;
  // The ray direction after angular jitter (unchanged when off).
  Eigen::Vector3f jitter(const Eigen::Vector3f& dir, uint64_t frame, uint64_t ray) const;
  Eigen::Vector3f jitter(const Eigen::Vector3f& dir, const NoiseDraws& draws, uint64_t ray) const;
  // Groups samples into echoes (sorted by range) and picks the returns of the return mode.
  std::vector<Echo> form_echoes(std::vector<SurfaceSample> samples) const;
  void select_returns(std::vector<Echo>& echoes) const;
  // Intensity of a clean echo: rho * cos / R^2 * exp(-2aR).
  double intensity(double reflectivity, double cos_incidence, double range_m) const;
  double snr(double intensity) const;
  double range_sigma(double range_m, double snr) const;
  double detection_probability(double snr, double cos_incidence) const;
  double beam_bias(int beam) const { return bias_[beam]; }
  // Applies bias, noise, detection, dropout, quantisation and limits to one echo of one ray.
  NoisyReturn apply(const Echo& echo, int beam, uint64_t frame, uint64_t ray, int return_index) const;
  NoisyReturn apply(const Echo& echo, int beam, const NoiseDraws& draws, uint64_t ray,
                    int return_index) const;

 private:
  NoiseConfig config_;
  double min_range_, max_range_, quantum_, snr_scale_;
  // Per-ray constants of the config: the SNR range model chosen, cos of the grazing limit.
  bool snr_range_model_ = false;
  double cos_max_incidence_ = 0.0;
  uint64_t seed_;
  std::vector<double> bias_;
  std::vector<std::vector<FootprintSample>> footprints_;
};

}  // namespace bml::sensors
