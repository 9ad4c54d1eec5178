#include "bml/sensors/noise_model.hpp"

#include <algorithm>
#include <bml/core/rng.hpp>
#include <cmath>

namespace bml::sensors {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Draws per (ray, return) in a frame stream: one Philox block. The jitter stream uses words 0
// and 1 of a ray's first return; the return stream all four words of each return.
constexpr uint64_t kSlots = 4;
enum JitterSlot : uint64_t { kJitterA = 0, kJitterB = 1 };
enum ReturnSlot : uint64_t { kDetect = 0, kDrop = 1, kRangeA = 2, kRangeB = 3 };

// Uniform in (0, 1) from one 32-bit draw (one Philox block per call).
double unit_at(const Stream& s, uint64_t k) {
  return (s.bits_at(k) + 0.5) * 0x1.0p-32;
}

// Standard normal from two draws of a stream, at fixed positions (Box-Muller).
double normal_at(const Stream& s, uint64_t a, uint64_t b) {
  return std::sqrt(-2.0 * std::log(unit_at(s, a))) * std::cos(2.0 * M_PI * unit_at(s, b));
}

// The open unit interval from one 32-bit draw in single precision: at least 2^-33, at most 1.
float unit_float(uint32_t w) {
  return static_cast<float>(w) * 0x1.0p-32f + 0x1.0p-33f;
}

// Box-Muller in single precision from two 32-bit draws (per-ray angular and range offsets need
// no more): the radius of draw a, the angle of draw b.
float box_muller_radius(uint32_t a) {
  return std::sqrt(-2.0f * std::log(unit_float(a)));
}
float box_muller_angle(uint32_t b) {
  return 2.0f * static_cast<float>(M_PI) * (static_cast<float>(b) * 0x1.0p-32f);
}

// The draws of ray `ray`, echo `ret` (returns share the jitter draws of their ray).
uint64_t block_of_return(uint64_t ray, int ret) {
  return (ray * 4 + static_cast<uint64_t>(ret)) * kSlots / 4;
}

}  // namespace

NoiseConfig NoiseConfig::clean() {
  NoiseConfig c;
  c.enabled = false;
  c.bias = c.range_noise = c.angular_jitter = c.detection = c.dropout = c.footprint = false;
  c.quantisation = c.range_limits = false;
  return c;
}

NoiseModel::NoiseModel(const NoiseConfig& config, const SensorModel& model, uint64_t seed)
    : config_(config),
      min_range_(model.min_range_m),
      max_range_(model.max_range_m),
      quantum_(model.range_quantum_m),
      snr_range_model_(config.range_model == "snr"),
      cos_max_incidence_(std::cos(config.max_incidence_deg * kDeg)),
      seed_(seed) {
  // SNR scale: a 10 % Lambertian target at normal incidence and the 10 % range sits at the
  // detection threshold.
  const double r10 = model.range_at_10pct_m;
  snr_scale_ =
      config_.snr_threshold / (0.1 / (r10 * r10) * std::exp(-2.0 * config_.atmospheric_loss_per_m * r10));

  // Per-beam bias, fixed for this sensor instance (seed).
  const Stream bias_stream(seed, 0, "noise/beam_bias");
  bias_.assign(model.beams.size(), 0.0);
  if (config_.enabled && config_.bias) {
    for (size_t b = 0; b < bias_.size(); ++b)
      bias_[b] = config_.bias_sigma_m * normal_at(bias_stream, 2 * b, 2 * b + 1);
  }

  // Footprint sub-rays: centre plus rings of 6k samples out to the 1/e^2 radius, Gaussian
  // weights exp(-2 rho^2 / w^2) normalised to 1.
  footprints_.resize(model.beams.size());
  for (size_t b = 0; b < model.beams.size(); ++b) {
    const double wh = 0.5 * model.beams[b].divergence_h_rad, wv = 0.5 * model.beams[b].divergence_v_rad;
    std::vector<FootprintSample>& fp = footprints_[b];
    fp.push_back({0.0f, 0.0f, 1.0f});
    const int rings = config_.footprint_rings;
    for (int k = 1; k <= rings; ++k) {
      const double rho = static_cast<double>(k) / rings;
      const double w = std::exp(-2.0 * rho * rho);
      for (int j = 0; j < 6 * k; ++j) {
        const double a = 2.0 * M_PI * j / (6 * k) + (k % 2) * M_PI / (6 * k);
        fp.push_back({static_cast<float>(rho * wh * std::cos(a)), static_cast<float>(rho * wv * std::sin(a)),
                      static_cast<float>(w)});
      }
    }
    double total = 0.0;
    for (const auto& s : fp) total += s.weight;
    for (auto& s : fp) s.weight = static_cast<float>(s.weight / total);
  }
}

int NoiseModel::max_returns() const {
  if (!footprint_enabled()) return 1;
  return config_.return_mode == "dual" ? 2 : 1;
}

NoiseDraws NoiseModel::draws(uint64_t frame) const {
  return {Stream(seed_, frame, "noise/jitter"), Stream(seed_, frame, "noise/return")};
}

double NoiseModel::max_direction_error_rad() const {
  double e = 0.0;
  // unit_float() >= 2^-33, so the Box-Muller radius is below sqrt(66 ln 2) = 6.77 sigma.
  if (config_.enabled && config_.angular_jitter) e += 6.8 * config_.jitter_sigma_deg * kDeg;
  if (footprint_enabled()) {
    double fp = 0.0;
    for (const auto& beam : footprints_)
      for (const auto& s : beam) fp = std::max<double>(fp, std::hypot(s.offset_h, s.offset_v));
    e += fp;
  }
  return e;
}

Eigen::Vector3f NoiseModel::jitter(const Eigen::Vector3f& dir, uint64_t frame, uint64_t ray) const {
  return jitter(dir, draws(frame), ray);
}

NoisyReturn NoiseModel::apply(const Echo& echo, int beam, uint64_t frame, uint64_t ray,
                              int return_index) const {
  return apply(echo, beam, draws(frame), ray, return_index);
}

Eigen::Vector3f NoiseModel::jitter(const Eigen::Vector3f& dir, const NoiseDraws& draws, uint64_t ray) const {
  if (!config_.enabled || !config_.angular_jitter || config_.jitter_sigma_deg <= 0.0) return dir;
  const auto sigma = static_cast<float>(config_.jitter_sigma_deg * kDeg);
  static_assert(kJitterA == 0 && kJitterB == 1);
  const auto words = draws.jitter.block_at(block_of_return(ray, 0));
  const float radius = box_muller_radius(words[kJitterA]), angle = box_muller_angle(words[kJitterB]);
  const float a = radius * std::cos(angle) * sigma, b = radius * std::sin(angle) * sigma;
  // Two axes perpendicular to the ray: dir x Z, or dir x X near the poles, normalised.
  const bool steep = std::abs(dir.z()) >= 0.9f;
  const Eigen::Vector3f side = steep ? Eigen::Vector3f(0.0f, dir.z(), -dir.y()) : Eigen::Vector3f(dir.y(), -dir.x(), 0.0f);
  const Eigen::Vector3f e1 = side / std::sqrt(side.squaredNorm());
  const Eigen::Vector3f e2 = dir.cross(e1);
  const Eigen::Vector3f v = dir + a * e1 + b * e2;
  // Normalised: within 2e-4 of unit length, 1/sqrt(q) ~ 1 - (q - 1) / 2 is off by 3/8 (q - 1)^2,
  // under float rounding, with no square root or division per ray.
  const float q = v.squaredNorm();
  return std::abs(q - 1.0f) < 2e-4f ? Eigen::Vector3f(v * (1.5f - 0.5f * q)) : Eigen::Vector3f(v / std::sqrt(q));
}

double NoiseModel::intensity(double reflectivity, double cos_incidence, double range_m) const {
  const double r = std::max(range_m, 1e-3);
  const double e = reflectivity * cos_incidence / (r * r);
  return config_.atmospheric_loss_per_m == 0.0 ? e : e * std::exp(-2.0 * config_.atmospheric_loss_per_m * r);
}

double NoiseModel::snr(double intensity) const {
  return snr_scale_ * intensity;
}

double NoiseModel::range_sigma(double range_m, double snr) const {
  double sigma = 0.0;
  if (snr_range_model_) {
    sigma = config_.snr_sigma_ref_m * std::pow(config_.snr_ref / std::max(snr, 1e-9), config_.snr_exponent);
  } else {
    sigma = config_.sigma0_m + config_.sigma_per_m * range_m;
  }
  return std::min(sigma, config_.max_sigma_m);
}

double NoiseModel::detection_probability(double snr, double cos_incidence) const {
  if (cos_incidence < cos_max_incidence_) return 0.0;
  // In single precision (relative error ~1e-7): it only decides against one 32-bit draw.
  const auto ratio = static_cast<float>(std::clamp(snr / config_.snr_threshold, 1e-30, 1e30));
  const float x = std::log(ratio) / static_cast<float>(config_.detection_width);
  return 1.0f / (1.0f + std::exp(-x));
}

std::vector<Echo> NoiseModel::form_echoes(std::vector<SurfaceSample> samples) const {
  std::vector<Echo> echoes;
  std::sort(samples.begin(), samples.end(),
            [](const SurfaceSample& a, const SurfaceSample& b) { return a.range_m < b.range_m; });
  // Consecutive samples closer than the separation merge; range is energy-weighted.
  double e_sum = 0.0, r_sum = 0.0, c_sum = 0.0, rho_sum = 0.0, best = -1.0;
  float last = 0.0f;
  uint32_t dominant = 0;
  auto flush = [&] {
    if (e_sum <= 0.0) return;
    echoes.push_back({r_sum / e_sum, e_sum, c_sum / e_sum, rho_sum / e_sum, dominant});
    e_sum = r_sum = c_sum = rho_sum = 0.0;
    best = -1.0;
  };
  for (const auto& s : samples) {
    if (e_sum > 0.0 && s.range_m - last > config_.echo_separation_m) flush();
    const double e = s.weight * intensity(s.reflectivity, s.cos_incidence, s.range_m);
    e_sum += e;
    r_sum += e * s.range_m;
    c_sum += e * s.cos_incidence;
    rho_sum += e * s.reflectivity;
    if (e > best) {
      best = e;
      dominant = s.sub_index;
    }
    last = s.range_m;
  }
  flush();
  // Echo cos/rho above are energy-weighted; energy stays the footprint-weighted sum.
  return echoes;
}

void NoiseModel::select_returns(std::vector<Echo>& echoes) const {
  if (echoes.size() <= 1) return;
  auto strongest = std::max_element(echoes.begin(), echoes.end(),
                                    [](const Echo& a, const Echo& b) { return a.energy < b.energy; });
  const std::string& mode = config_.return_mode;
  if (mode == "first") {
    echoes.resize(1);
  } else if (mode == "last") {
    echoes = {echoes.back()};
  } else if (mode == "dual" && strongest != echoes.end() - 1) {
    echoes = {*strongest, echoes.back()};
  } else if (mode == "dual") {
    echoes = {echoes.back()};
  } else {
    echoes = {*strongest};
  }
}

NoisyReturn NoiseModel::apply(const Echo& echo, int beam, const NoiseDraws& draws, uint64_t ray,
                              int return_index) const {
  NoisyReturn out;
  out.clean_range_m = echo.range_m;
  out.intensity = echo.energy;
  out.snr = snr(echo.energy);
  out.range_m = echo.range_m;
  out.kept = true;
  if (!config_.enabled) return out;
  // The echo's four draws, one Philox block: detection, dropout, and the range noise pair.
  const auto w = draws.ret.block_at(block_of_return(ray, return_index));
  const auto unit = [](uint32_t v) { return (v + 0.5) * 0x1.0p-32; };
  // Bias and Gaussian range noise along the ray.
  if (config_.bias) out.range_m += bias_[beam];
  if (config_.range_noise) {
    const double sigma = range_sigma(echo.range_m, out.snr);
    const float n = box_muller_radius(w[kRangeA]) * std::cos(box_muller_angle(w[kRangeB]));
    out.range_m += sigma * n;
  }
  // Detection from SNR and incidence, then random dropout.
  if (config_.detection) {
    const double p = detection_probability(out.snr, echo.cos_incidence);
    if (p < 1.0 && unit(w[kDetect]) >= p) out.kept = false;
  }
  if (config_.dropout && unit(w[kDrop]) < config_.dropout_probability) out.kept = false;
  if (config_.quantisation && quantum_ > 0.0) out.range_m = std::round(out.range_m / quantum_) * quantum_;
  if (config_.range_limits && (out.range_m < min_range_ || out.range_m > max_range_)) out.kept = false;
  return out;
}

}  // namespace bml::sensors
