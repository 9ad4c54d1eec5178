#include "bml/scenes/terrain.hpp"

#include <bml/core/rng.hpp>
#include <bml/scenes/primitives.hpp>
#include <algorithm>
#include <cmath>

namespace bml::scenes {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kWaves = 8;

// 0 at the grid's border, 1 from `ramp` inside it on, smooth in between.
double window(double x, double y, double extent, double ramp) {
  const auto s = [&](double d) {
    const double u = std::clamp(d / ramp, 0.0, 1.0);
    return u * u * (3 - 2 * u);
  };
  return s(extent - std::abs(x)) * s(extent - std::abs(y));
}

}  // namespace

Terrain Terrain::sample(const GroundSpec& spec, uint64_t seed, uint64_t sequence) {
  Terrain t;
  if (spec.kind == "plane") return t;
  const double g = std::tan(spec.slope_deg * kDeg);
  t.gx_ = g * std::cos(spec.slope_azimuth_deg * kDeg);
  t.gy_ = g * std::sin(spec.slope_azimuth_deg * kDeg);
  t.n_ = std::max(1, static_cast<int>(std::lround(2 * spec.extent_m / spec.cell_m)));
  t.extent_ = spec.extent_m;
  t.cell_ = 2 * spec.extent_m / t.n_;

  // Bumps: sinusoids of random direction, phase and wavelength in [0.3, 1] x wavelength_m,
  // weighted by wavelength and normalised so that they stay within +-amplitude_m.
  struct Wave {
    double kx, ky, phase, weight;
  };
  std::vector<Wave> waves;
  double total = 0;
  if (spec.kind == "heightfield" && spec.amplitude_m > 0) {
    Stream rng(seed, sequence, "scene/terrain");
    for (int k = 0; k < kWaves; ++k) {
      const double lambda = spec.wavelength_m * rng.uniform(0.3, 1.0);
      const double dir = rng.uniform(-M_PI, M_PI);
      const double phase = rng.uniform(-M_PI, M_PI);
      waves.push_back({2 * M_PI / lambda * std::cos(dir), 2 * M_PI / lambda * std::sin(dir), phase, lambda});
      total += lambda;
    }
  }
  const int s = t.samples();
  t.heights_.resize(static_cast<size_t>(s) * s);
  for (int r = 0; r < s; ++r)
    for (int c = 0; c < s; ++c) {
      const double x = -t.extent_ + c * t.cell_, y = -t.extent_ + r * t.cell_;
      double bumps = 0;
      for (const auto& w : waves) bumps += w.weight * std::sin(w.kx * x + w.ky * y + w.phase);
      if (total > 0) bumps *= spec.amplitude_m / total * window(x, y, t.extent_, spec.wavelength_m);
      t.heights_[static_cast<size_t>(r) * s + c] = static_cast<float>(t.plane(x, y) + bumps);
    }
  return t;
}

double Terrain::height(double x, double y) const {
  if (flat()) return 0.0;
  const double u = (x + extent_) / cell_, v = (y + extent_) / cell_;
  if (u < 0 || v < 0 || u > n_ || v > n_) return plane(x, y);
  const int c = std::min(static_cast<int>(u), n_ - 1), r = std::min(static_cast<int>(v), n_ - 1);
  const double a = u - c, b = v - r;
  const int s = samples();
  const auto h = [&](int dr, int dc) { return static_cast<double>(heights_[static_cast<size_t>(r + dr) * s + c + dc]); };
  // The cell's two triangles split along its (0, 0)-(1, 1) diagonal, as in mesh().
  if (a >= b) return h(0, 0) + a * (h(0, 1) - h(0, 0)) + b * (h(1, 1) - h(0, 1));
  return h(0, 0) + b * (h(1, 0) - h(0, 0)) + a * (h(1, 1) - h(1, 0));
}

double Terrain::floor_under(const Eigen::Vector2d& centre, const Eigen::Vector2d& half, double yaw) const {
  if (flat()) return 0.0;
  const Eigen::Rotation2Dd rot(yaw);
  double low = height(centre.x(), centre.y());
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j) {
      const Eigen::Vector2d p = centre + rot * Eigen::Vector2d(i * half.x(), j * half.y());
      low = std::min(low, height(p.x(), p.y()));
    }
  return low;
}

sensors::TriangleMesh Terrain::mesh() const {
  if (flat()) return ground_mesh(kGroundHalfWidth, 10);
  sensors::TriangleMesh m;
  const int s = samples();
  for (int r = 0; r < s; ++r)
    for (int c = 0; c < s; ++c)
      m.add_vertex({static_cast<float>(-extent_ + c * cell_), static_cast<float>(-extent_ + r * cell_),
                    heights_[static_cast<size_t>(r) * s + c]});
  const auto id = [&](int r, int c) { return static_cast<uint32_t>(r * s + c); };
  for (int r = 0; r < n_; ++r)
    for (int c = 0; c < n_; ++c) {
      m.add_triangle(id(r, c), id(r, c + 1), id(r + 1, c + 1));
      m.add_triangle(id(r, c), id(r + 1, c + 1), id(r + 1, c));
    }

  // The plane around the grid: concentric squares out to the patch's edge, each twice as wide
  // with half as many border vertices while that keeps an even count, joined by strips that
  // share their vertices: no cracks and no slivers (counter-clockwise seen from above).
  const double R = std::max(kGroundHalfWidth, 2 * extent_);
  std::vector<uint32_t> inner;  // border loop from (-a, -a), counter-clockwise, 4 m vertices
  for (int side = 0; side < 4; ++side)
    for (int i = 0; i < n_; ++i)
      inner.push_back(side == 0 ? id(0, i) : side == 1 ? id(i, n_) : side == 2 ? id(n_, n_ - i) : id(n_ - i, 0));
  double a = extent_;
  int segments = n_;
  while (a < R) {
    const double b = std::min(2 * a, R);
    const bool halve = segments % 2 == 0 && segments >= 8;
    const int next = halve ? segments / 2 : segments;
    std::vector<uint32_t> outer;
    for (int side = 0; side < 4; ++side)
      for (int i = 0; i < next; ++i) {
        const double u = -b + 2 * b * i / next;
        const Eigen::Vector2d p = side == 0 ? Eigen::Vector2d(u, -b)
                                  : side == 1 ? Eigen::Vector2d(b, u)
                                  : side == 2 ? Eigen::Vector2d(-u, b)
                                              : Eigen::Vector2d(-b, -u);
        outer.push_back(static_cast<uint32_t>(m.vertex_count()));
        m.add_vertex({static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(plane(p.x(), p.y()))});
      }
    const size_t in = inner.size(), out = outer.size();
    for (size_t j = 0; j < out; ++j) {
      const uint32_t b0 = outer[j], b1 = outer[(j + 1) % out];
      if (halve) {
        const uint32_t a0 = inner[2 * j], a1 = inner[2 * j + 1], a2 = inner[(2 * j + 2) % in];
        m.add_triangle(a0, b0, a1);
        m.add_triangle(a1, b0, b1);
        m.add_triangle(a1, b1, a2);
      } else {
        const uint32_t a0 = inner[j], a1 = inner[(j + 1) % in];
        m.add_triangle(a0, b0, a1);
        m.add_triangle(a1, b0, b1);
      }
    }
    inner = std::move(outer);
    a = b;
    segments = next;
  }
  return m;
}

bodies::MotionClip on_terrain(const bodies::MotionClip& clip, const Terrain& terrain,
                              const Eigen::Isometry3d& world_from_body) {
  if (terrain.flat()) return clip;
  bodies::MotionClip out = clip;
  const Eigen::Vector3d up_in_body = world_from_body.linear().transpose() * Eigen::Vector3d::UnitZ();
  for (int f = 0; f < clip.frames(); ++f) {
    const Eigen::Vector3d root = world_from_body * Eigen::Vector3d(clip.trans.row(f).transpose());
    out.trans.row(f) += (terrain.height(root.x(), root.y()) * up_in_body).transpose();
  }
  return out;
}

}  // namespace bml::scenes
