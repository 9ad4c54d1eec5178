#include "bml/sensors/noise_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bml/sensors/builtin_sensors.hpp"
#include "bml/sensors/demo_scene.hpp"
#include "bml/sensors/sweep.hpp"

namespace bml::sensors {
namespace {

constexpr int kRays = 20000;

// Only the named stages on.
NoiseConfig only(std::initializer_list<bool NoiseConfig::*> stages) {
  NoiseConfig c = NoiseConfig::clean();
  c.enabled = true;
  for (auto s : stages) c.*s = true;
  return c;
}

Echo echo_at(double range, double rho = 0.8, double cos = 1.0) {
  Echo e;
  e.range_m = range;
  e.cos_incidence = cos;
  e.reflectivity = rho;
  e.energy = rho * cos / (range * range);
  return e;
}

struct Stats {
  double mean = 0, sd = 0;
  size_t kept = 0;
};
Stats returns(const NoiseModel& nm, const Echo& e, int beam = 0, uint64_t frame = 0) {
  double s = 0, s2 = 0;
  Stats st;
  for (int i = 0; i < kRays; ++i) {
    const NoisyReturn r = nm.apply(e, beam, frame, i, 0);
    EXPECT_DOUBLE_EQ(r.clean_range_m, e.range_m);
    if (!r.kept) continue;
    ++st.kept;
    s += r.range_m;
    s2 += r.range_m * r.range_m;
  }
  st.mean = s / st.kept;
  st.sd = std::sqrt(std::max(0.0, s2 / st.kept - st.mean * st.mean));
  return st;
}

const SensorModel& os1() {
  static const SensorModel m = builtin_sensor("os1-128");
  return m;
}

TEST(NoiseModel, LinearRangeSigmaGrowsWithDistance) {
  NoiseConfig c = only({&NoiseConfig::range_noise});
  c.sigma0_m = 0.01;
  c.sigma_per_m = 0.001;
  const NoiseModel nm(c, os1(), 1);
  for (double d : {5.0, 50.0}) {
    const Stats s = returns(nm, echo_at(d));
    const double sigma = 0.01 + 0.001 * d;
    EXPECT_EQ(s.kept, static_cast<size_t>(kRays));
    EXPECT_NEAR(s.sd, sigma, 0.03 * sigma) << d;
    EXPECT_NEAR(s.mean, d, 4 * sigma / std::sqrt(kRays)) << d;
  }
}

TEST(NoiseModel, SnrRangeSigmaFollowsThePowerLaw) {
  NoiseConfig c = only({&NoiseConfig::range_noise});
  c.range_model = "snr";
  const NoiseModel nm(c, os1(), 2);
  // Two echoes whose SNR differ by 16x: sigma ratio 16^0.7.
  const Echo strong = echo_at(5.0), weak = echo_at(20.0);
  EXPECT_NEAR(nm.snr(weak.energy) * 16, nm.snr(strong.energy), 1e-9);
  const Stats a = returns(nm, strong), b = returns(nm, weak);
  EXPECT_NEAR(a.sd, nm.range_sigma(5.0, nm.snr(strong.energy)), 0.03 * a.sd);
  EXPECT_NEAR(b.sd / a.sd, std::pow(16.0, 0.7), 0.05 * std::pow(16.0, 0.7));
  EXPECT_NEAR(nm.range_sigma(1.0, c.snr_ref), c.snr_sigma_ref_m, 1e-12);
}

TEST(NoiseModel, PerBeamBiasIsConstantPerBeamAndSpreadAcrossBeams) {
  NoiseConfig c = only({&NoiseConfig::bias});
  c.bias_sigma_m = 0.02;
  const NoiseModel nm(c, os1(), 3);
  double s = 0, s2 = 0;
  for (int b = 0; b < 128; ++b) {
    const double r0 = nm.apply(echo_at(10.0), b, 0, 0, 0).range_m;
    EXPECT_DOUBLE_EQ(nm.apply(echo_at(10.0), b, 7, 999, 0).range_m, r0);
    EXPECT_NEAR(r0 - 10.0, nm.beam_bias(b), 1e-12);
    s += nm.beam_bias(b);
    s2 += nm.beam_bias(b) * nm.beam_bias(b);
  }
  const double sd = std::sqrt(s2 / 128 - (s / 128) * (s / 128));
  EXPECT_NEAR(sd, 0.02, 0.006);
  // Another sensor instance (seed) has other biases.
  EXPECT_NE(NoiseModel(c, os1(), 4).beam_bias(0), nm.beam_bias(0));
}

TEST(NoiseModel, AngularJitterHasItsSigma) {
  NoiseConfig c = only({&NoiseConfig::angular_jitter});
  c.jitter_sigma_deg = 0.1;
  const NoiseModel nm(c, os1(), 5);
  const Eigen::Vector3f d = Eigen::Vector3f(1, 2, 0.5f).normalized();
  // Two fixed axes across the beam: the offsets along each, their covariance, their quadrants.
  const Eigen::Vector3f u = d.cross(Eigen::Vector3f::UnitZ()).normalized(), v = d.cross(u);
  double s2 = 0, su = 0, sv = 0, suv = 0;
  int quadrant[4] = {0, 0, 0, 0};
  for (int i = 0; i < kRays; ++i) {
    const Eigen::Vector3f j = nm.jitter(d, 0, i);
    EXPECT_NEAR(j.norm(), 1.0f, 1e-5f);
    const double a = std::acos(std::min(1.0f, j.dot(d)));
    s2 += a * a;
    const double x = j.dot(u), y = j.dot(v);
    su += x * x;
    sv += y * y;
    suv += x * y;
    ++quadrant[(x < 0 ? 1 : 0) + (y < 0 ? 2 : 0)];
  }
  // Two axes: E[angle^2] = 2 sigma^2, sigma^2 along each, uncorrelated, every direction alike.
  const double sigma = 0.1 * M_PI / 180;
  EXPECT_NEAR(std::sqrt(s2 / kRays / 2), sigma, 0.03 * sigma);
  EXPECT_NEAR(std::sqrt(su / kRays), sigma, 0.04 * sigma);
  EXPECT_NEAR(std::sqrt(sv / kRays), sigma, 0.04 * sigma);
  EXPECT_NEAR(suv / kRays, 0.0, 0.05 * sigma * sigma);
  for (int q : quadrant) EXPECT_NEAR(static_cast<double>(q) / kRays, 0.25, 0.02);
  EXPECT_EQ(NoiseModel(NoiseConfig::clean(), os1(), 5).jitter(d, 0, 1), d);
}

TEST(NoiseModel, DetectionFollowsSnrAndIncidence) {
  NoiseConfig c = only({&NoiseConfig::detection});
  const NoiseModel nm(c, os1(), 6);
  // A 10 % target at the 10 % range sits at the threshold: half are detected.
  const Echo at10 = echo_at(os1().range_at_10pct_m, 0.1);
  EXPECT_NEAR(nm.detection_probability(nm.snr(at10.energy), 1.0), 0.5, 1e-6);
  // Single precision agrees with the logistic in double from faint to bright.
  for (double snr = 1e-3; snr < 1e7; snr *= 1.37) {
    const double x = std::log(snr / c.snr_threshold) / c.detection_width;
    EXPECT_NEAR(nm.detection_probability(snr, 1.0), 1.0 / (1.0 + std::exp(-x)), 2e-6) << snr;
  }
  EXPECT_NEAR(static_cast<double>(returns(nm, at10).kept) / kRays, 0.5, 0.015);
  // Twice the SNR: logistic(ln 2 / w).
  const Echo brighter = echo_at(os1().range_at_10pct_m, 0.2);
  const double p = 1.0 / (1.0 + std::exp(-std::log(2.0) / c.detection_width));
  EXPECT_NEAR(static_cast<double>(returns(nm, brighter).kept) / kRays, p, 0.015);
  // Grazing incidence beyond the limit: nothing.
  EXPECT_EQ(returns(nm, echo_at(5.0, 0.8, std::cos(89.5 * M_PI / 180))).kept, 0u);
  EXPECT_EQ(returns(nm, echo_at(5.0, 0.8, 1.0)).kept, static_cast<size_t>(kRays));
}

TEST(NoiseModel, RandomDropoutHasItsProbability) {
  NoiseConfig c = only({&NoiseConfig::dropout});
  c.dropout_probability = 0.3;
  const NoiseModel nm(c, os1(), 7);
  EXPECT_NEAR(static_cast<double>(returns(nm, echo_at(5.0)).kept) / kRays, 0.7, 0.015);
}

TEST(NoiseModel, IntensityIsLambertianOverRangeSquaredWithAtmosphere) {
  NoiseConfig c = NoiseConfig::clean();
  const NoiseModel plain(c, os1(), 0);
  EXPECT_DOUBLE_EQ(plain.intensity(0.5, 0.8, 4.0), 0.5 * 0.8 / 16.0);
  c.atmospheric_loss_per_m = 0.01;
  const NoiseModel foggy(c, os1(), 0);
  EXPECT_NEAR(foggy.intensity(0.5, 0.8, 4.0), 0.5 * 0.8 / 16.0 * std::exp(-0.08), 1e-15);
}

TEST(NoiseModel, QuantisationAndRangeLimits) {
  NoiseConfig c = only({&NoiseConfig::range_noise, &NoiseConfig::quantisation, &NoiseConfig::range_limits});
  const NoiseModel nm(c, os1(), 8);
  for (int i = 0; i < 1000; ++i) {
    const NoisyReturn r = nm.apply(echo_at(7.3), 0, 0, i, 0);
    EXPECT_NEAR(r.range_m / 0.001, std::round(r.range_m / 0.001), 1e-6);
  }
  EXPECT_FALSE(nm.apply(echo_at(0.3), 0, 0, 0, 0).kept);    // below OS1's 0.8 m
  EXPECT_FALSE(nm.apply(echo_at(130.0), 0, 0, 0, 0).kept);  // beyond 120 m
  EXPECT_TRUE(nm.apply(echo_at(60.0), 0, 0, 0, 0).kept);
}

TEST(NoiseModel, DrawsAreKeyedBySeedFrameAndRay) {
  const NoiseModel nm(NoiseConfig{}, os1(), 9);
  const Echo e = echo_at(3.0);
  EXPECT_EQ(nm.apply(e, 5, 2, 77, 0).range_m, nm.apply(e, 5, 2, 77, 0).range_m);
  EXPECT_NE(nm.apply(e, 5, 2, 77, 0).range_m, nm.apply(e, 5, 3, 77, 0).range_m);
  EXPECT_NE(nm.apply(e, 5, 2, 77, 0).range_m, nm.apply(e, 5, 2, 78, 0).range_m);
  EXPECT_NE(nm.apply(e, 5, 2, 77, 0).range_m,
            NoiseModel(NoiseConfig{}, os1(), 10).apply(e, 5, 2, 77, 0).range_m);
}

TEST(NoiseModel, FootprintEchoesMixAndSplit) {
  NoiseConfig c = only({&NoiseConfig::footprint});
  c.footprint_rings = 2;
  c.echo_separation_m = 0.5;
  NoiseModel nm(c, os1(), 0);
  const auto& fp = nm.footprint(0);
  ASSERT_EQ(fp.size(), 19u);
  double total = 0;
  for (const auto& s : fp) total += s.weight;
  EXPECT_NEAR(total, 1.0, 1e-6);
  EXPECT_GT(fp[0].weight, fp[18].weight);
  // Two surfaces 0.2 m apart merge into one echo between them (a mixed pixel).
  std::vector<SurfaceSample> s = {{5.0f, 1, 0.5f, 0.5f, 0}, {5.2f, 1, 0.5f, 0.5f, 1}};
  std::vector<Echo> e = nm.form_echoes(s);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_GT(e[0].range_m, 5.0);
  EXPECT_LT(e[0].range_m, 5.2);
  const double w5 = 0.5 * 0.5 / 25.0, w52 = 0.5 * 0.5 / (5.2 * 5.2);
  EXPECT_NEAR(e[0].range_m, (w5 * 5.0 + w52 * 5.2) / (w5 + w52), 1e-6);
  // 2 m apart: two echoes; the modes pick from them.
  s = {{7.0f, 1, 0.9f, 0.2f, 0}, {5.0f, 1, 0.5f, 0.8f, 1}};
  e = nm.form_echoes(s);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_FLOAT_EQ(e[0].range_m, 5.0);
  for (const auto& [mode, want] : std::vector<std::pair<std::string, std::vector<double>>>{
           {"strongest", {5.0}}, {"first", {5.0}}, {"last", {7.0}}, {"dual", {5.0, 7.0}}}) {
    c.return_mode = mode;
    NoiseModel m2(c, os1(), 0);
    std::vector<Echo> sel = e;
    m2.select_returns(sel);
    ASSERT_EQ(sel.size(), want.size()) << mode;
    for (size_t i = 0; i < want.size(); ++i) EXPECT_FLOAT_EQ(sel[i].range_m, want[i]) << mode;
  }
}

// A plate at 5 m partly in front of a wall at 8 m, cast through a full sweep.
PointFrame edge_scan(const NoiseConfig& c) {
  SensorModel m = builtin_sensor("os1-128-2048x10");
  m.lidar_to_sensor = Eigen::Isometry3d::Identity();
  m.beams.set_divergence(0.01, 0.01);  // exaggerated footprint: 5 cm at 5 m
  const FiringSchedule schedule(m);
  RayCaster caster;
  caster.add_static_mesh(make_box({8.1f, 0, 0}, {0.1f, 4, 4}), {});
  caster.add_static_mesh(make_box({5.0f, 1.0f, 0}, {0.05f, 1.0f, 4}), {});
  caster.commit();
  const NoiseModel nm(c, m, 11);
  Sweep sweep(schedule, &nm);
  return sweep.run(caster, nullptr, nullptr, SweepOptions{});
}

TEST(NoiseModel, DivergenceGivesMixedPixelsAndDualReturnsAtEdges) {
  NoiseConfig c = only({&NoiseConfig::footprint});
  auto count = [](const PointFrame& f, auto pred) {
    size_t n = 0;
    for (size_t i = 0; i < f.size(); ++i) n += pred(f, i);
    return n;
  };
  // Neither on the plate's face (x = 4.95) nor on the wall (x = 8).
  auto mixed = [](const PointFrame& f, size_t i) { return f.x[i] > 4.97f && f.x[i] < 7.98f; };
  auto second = [](const PointFrame& f, size_t i) { return f.return_index[i] == 1; };
  // No footprint: only the two surfaces.
  EXPECT_EQ(count(edge_scan(NoiseConfig::clean()), mixed), 0u);
  // One wide echo per ray: mixed pixels between plate and wall at the edge.
  c.echo_separation_m = 5.0;
  const PointFrame wide = edge_scan(c);
  EXPECT_GT(count(wide, mixed), 20u);
  EXPECT_EQ(count(wide, second), 0u);
  // Separate echoes, dual mode: second returns at the edge, no mixed pixels.
  c.echo_separation_m = 0.3;
  c.return_mode = "dual";
  const PointFrame dual = edge_scan(c);
  EXPECT_EQ(count(dual, mixed), 0u);
  EXPECT_GT(count(dual, second), 20u);
}

TEST(NoiseModel, CleanRangeIsKeptBesideTheNoisyOne) {
  NoiseConfig c;
  c.detection = false;
  const PointFrame f = edge_scan(c);
  ASSERT_GT(f.size(), 1000u);
  // Clean ranges are the plate's or the wall's; noisy ones scatter around them (sigma >= 1 cm).
  double diff = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    EXPECT_GT(f.clean_range[i], 4.9f);
    EXPECT_LT(f.clean_range[i], 12.0f);
    diff += std::abs(f.range[i] - f.clean_range[i]);
  }
  EXPECT_GT(diff / f.size(), 0.003);
}

}  // namespace
}  // namespace bml::sensors
