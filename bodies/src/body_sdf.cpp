#include "body_sdf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "bml/bodies/skeleton.hpp"

namespace bml::bodies::detail {
namespace {

using Eigen::Vector3d;
using Kind = BodySdf::Kind;
using Primitive = BodySdf::Primitive;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSuperellipse = 2.3;

// The right-side part of a left-side part (identity for central parts).
int mirror_part(int part) {
  return kMirroredJoint[static_cast<size_t>(part)];
}

Vector3d mirror(const Vector3d& p) {
  return {-p.x(), p.y(), p.z()};
}

// Polynomial smooth minimum: blends only where |a - b| < k.
double smin(double a, double b, double k) {
  if (k <= 0) return std::min(a, b);
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}
double smax(double a, double b, double k) {
  return -smin(-a, -b, k);
}

// Tapered capsule from a (radius r1) to b (radius r2), exact distance.
double round_cone(const Vector3d& p, const Vector3d& a, const Vector3d& b, double r1, double r2) {
  const Vector3d ba = b - a;
  const double l2 = ba.squaredNorm();
  const double rr = r1 - r2;
  const double a2 = l2 - rr * rr;
  const double il2 = 1.0 / l2;
  const Vector3d pa = p - a;
  const double y = pa.dot(ba);
  const double z = y - l2;
  const double x2 = (pa * l2 - ba * y).squaredNorm();
  const double y2 = y * y * l2;
  const double z2 = z * z * l2;
  const double k = (rr > 0 ? 1.0 : rr < 0 ? -1.0 : 0.0) * rr * rr * x2;
  if ((z > 0 ? 1.0 : -1.0) * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - r2;
  if ((y > 0 ? 1.0 : -1.0) * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - r1;
  return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - r1;
}

// Ellipsoid with radii r centred at the origin (first-order distance bound).
double ellipsoid(const Vector3d& p, const Vector3d& r) {
  const double k0 = p.cwiseQuotient(r).norm();
  const double k1 = p.cwiseQuotient(r.cwiseProduct(r)).norm();
  if (k1 < 1e-12) return -r.minCoeff();
  return k0 * (k0 - 1.0) / k1;
}

// Axis-aligned box with half extents b and edge rounding r, centred at the origin.
double round_box(const Vector3d& p, const Vector3d& b, double r) {
  const Vector3d q = p.cwiseAbs() - b + Vector3d::Constant(r);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - r;
}

// Cubic Hermite interpolation of column c of the torso sections at height y.
double section_value(const std::vector<std::array<double, 4>>& s, double y, int c) {
  const size_t n = s.size();
  if (y <= s.front()[0]) return s.front()[size_t(c)];
  if (y >= s.back()[0]) return s.back()[size_t(c)];
  size_t i = 0;
  while (s[i + 1][0] < y) ++i;
  const auto slope = [&](size_t k) {
    const size_t lo = k == 0 ? 0 : k - 1, hi = std::min(k + 1, n - 1);
    return (s[hi][size_t(c)] - s[lo][size_t(c)]) / (s[hi][0] - s[lo][0]);
  };
  const double h = s[i + 1][0] - s[i][0];
  const double t = (y - s[i][0]) / h;
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * s[i][size_t(c)] + (t3 - 2 * t2 + t) * h * slope(i) +
         (-2 * t3 + 3 * t2) * s[i + 1][size_t(c)] + (t3 - t2) * h * slope(i + 1);
}

// Torso slabs per part (y ranges, blended by the skin-weight falloff).
struct Slab {
  int part;
  double lo, hi;
};
constexpr std::array<Slab, 4> kTorsoSlabs = {
    {{0, -kInf, 0.06}, {3, 0.06, 0.17}, {6, 0.17, 0.28}, {9, 0.28, kInf}}};

}  // namespace

BodySdf::BodySdf() {
  // Joints of the average adult (left side; the right side mirrors it).
  const auto set = [&](int k, double x, double y, double z) { joints_.row(k) << x, y, z; };
  set(0, 0, 0, 0);
  set(3, 0, 0.11, -0.02);
  set(6, 0, 0.235, -0.01);
  set(9, 0, 0.29, 0.0);
  set(12, 0, 0.485, -0.02);
  set(15, 0, 0.575, 0.0);
  set(1, 0.085, -0.08, -0.005);
  set(4, 0.10, -0.47, 0.0);
  set(7, 0.11, -0.87, -0.04);
  set(10, 0.12, -0.93, 0.085);
  set(13, 0.08, 0.42, -0.02);
  set(16, 0.18, 0.44, -0.015);
  set(18, 0.43, 0.44, -0.025);
  set(20, 0.675, 0.44, -0.02);
  set(22, 0.765, 0.44, -0.02);
  for (int k : {1, 4, 7, 10, 13, 16, 18, 20, 22})
    joints_.row(mirror_part(k)) = mirror(joints_.row(k).transpose()).transpose();
  const auto j = [&](int k) -> Vector3d { return joints_.row(k).transpose(); };

  // Torso cross-sections from the crotch to the base of the neck.
  sections_ = {{-0.150, 0.060, 0.050, 0.000}, {-0.100, 0.150, 0.095, -0.015}, {-0.030, 0.170, 0.105, -0.015},
               {0.050, 0.160, 0.100, -0.005}, {0.140, 0.140, 0.095, 0.005},   {0.230, 0.148, 0.103, 0.010},
               {0.320, 0.165, 0.110, 0.005},  {0.400, 0.170, 0.100, -0.005},  {0.450, 0.150, 0.085, -0.015},
               {0.490, 0.080, 0.060, -0.020}};

  const auto cone = [](int part, double blend, Vector3d a, Vector3d b, double r1, double r2) {
    return Primitive{Kind::kRoundCone, part, blend, a, b, r1, r2};
  };
  const auto ell = [](int part, double blend, Vector3d c, Vector3d r) {
    return Primitive{Kind::kEllipsoid, part, blend, c, r, 0, 0};
  };
  const auto box = [](int part, double blend, Vector3d c, Vector3d half, double round) {
    return Primitive{Kind::kRoundBox, part, blend, c, half, round, 0};
  };
  // Central primitives: torso, belly, neck, head.
  std::vector<Primitive> central = {
      Primitive{Kind::kTorso, 0, 0, Vector3d::Zero(), Vector3d::Zero(), 0, 0},
      ell(3, 0.03, {0, 0.07, 0.03}, {0.13, 0.10, 0.08}),
      cone(12, 0.03, {0, 0.44, -0.025}, {0, 0.59, -0.01}, 0.056, 0.05),
      ell(15, 0.03, {0, 0.65, 0.0}, {0.077, 0.10, 0.097}),
      ell(15, 0.03, {0, 0.615, 0.035}, {0.062, 0.08, 0.07}),
      ell(15, 0.02, {0, 0.565, 0.06}, {0.035, 0.03, 0.035}),
      ell(15, 0.01, {0, 0.627, 0.103}, {0.013, 0.024, 0.02}),
  };
  // Left-side primitives, mirrored for the right.
  std::vector<Primitive> left = {
      ell(0, 0.03, {0.068, -0.05, -0.07}, {0.078, 0.085, 0.055}),
      ell(9, 0.03, {0.075, 0.335, 0.08}, {0.075, 0.05, 0.036}),
      cone(13, 0.03, {0.02, 0.50, -0.03}, {0.16, 0.455, -0.02}, 0.05, 0.04),
      ell(16, 0.03, j(16) + Vector3d(0.01, 0.005, 0), {0.06, 0.055, 0.055}),
      cone(16, 0.02, j(16), j(18), 0.048, 0.037),
      ell(16, 0.02, j(16) + 0.45 * (j(18) - j(16)), {0.07, 0.042, 0.042}),
      cone(18, 0.02, j(18), j(20), 0.037, 0.026),
      ell(18, 0.02, j(18) + 0.3 * (j(20) - j(18)), {0.07, 0.036, 0.04}),
      box(20, 0.015, j(20) + Vector3d(0.045, -0.003, 0.0), {0.048, 0.019, 0.042}, 0.016),
      cone(20, 0.01, j(20) + Vector3d(0.03, -0.008, 0.035), j(20) + Vector3d(0.085, -0.012, 0.065), 0.013,
           0.010),
      box(22, 0.01, j(22) + Vector3d(0.045, -0.005, 0.0), {0.048, 0.0145, 0.040}, 0.013),
      cone(1, 0.03, j(1), j(4), 0.080, 0.050),
      ell(1, 0.03, j(1) + 0.35 * (j(4) - j(1)) + Vector3d(0, 0, 0.015), {0.062, 0.13, 0.065}),
      cone(4, 0.02, j(4), j(7), 0.047, 0.030),
      ell(4, 0.02, j(4) + Vector3d(0, -0.12, -0.025), {0.048, 0.10, 0.047}),
      ell(7, 0.02, j(7), {0.035, 0.05, 0.045}),
      box(7, 0.02, {0.115, -0.915, 0.0025}, {0.042, 0.035, 0.0975}, 0.03),
      box(10, 0.015, {0.12, -0.93, 0.125}, {0.04, 0.02, 0.045}, 0.018),
      ell(15, 0.01, {0.077, 0.63, -0.005}, {0.012, 0.03, 0.02}),
  };
  primitives_ = central;
  for (const auto& q : left) {
    primitives_.push_back(q);
    Primitive m = q;
    m.part = mirror_part(q.part);
    m.a = mirror(q.a);
    if (q.kind == Kind::kRoundCone) m.b = mirror(q.b);
    primitives_.push_back(m);
  }
}

double BodySdf::torso_distance(const Vector3d& p) const {
  const double a = section_value(sections_, p.y(), 1);
  const double b = section_value(sections_, p.y(), 2);
  const double cz = section_value(sections_, p.y(), 3);
  const double rho = std::pow(
      std::pow(std::abs(p.x()) / a, kSuperellipse) + std::pow(std::abs(p.z() - cz) / b, kSuperellipse),
      1.0 / kSuperellipse);
  const double radial = (rho - 1.0) * std::min(a, b);
  const double ends = std::max(sections_.front()[0] - p.y(), p.y() - sections_.back()[0]);
  return smax(radial, ends, 0.04);
}

double BodySdf::primitive_distance(const Primitive& q, const Vector3d& p) const {
  switch (q.kind) {
    case Kind::kRoundCone:
      return round_cone(p, q.a, q.b, q.r1, q.r2);
    case Kind::kEllipsoid:
      return ellipsoid(p - q.a, q.b);
    case Kind::kRoundBox:
      return round_box(p - q.a, q.b, q.r1);
    case Kind::kTorso:
      return torso_distance(p);
  }
  return kInf;
}

double BodySdf::distance(const Vector3d& p) const {
  double d = kInf;
  for (const auto& q : primitives_) {
    const double di = primitive_distance(q, p);
    d = d == kInf ? di : smin(d, di, q.blend);
  }
  return d;
}

std::array<double, kNumJoints> BodySdf::part_distances(const Vector3d& p) const {
  std::array<double, kNumJoints> d;
  d.fill(kInf);
  for (const auto& q : primitives_) {
    const double di = primitive_distance(q, p);
    if (q.kind == Kind::kTorso) {
      // The one torso surface, split into parts by height.
      for (const auto& s : kTorsoSlabs) {
        const double slab = std::max(s.lo - p.y(), p.y() - s.hi);
        d[size_t(s.part)] = std::min(d[size_t(s.part)], std::max(di, slab));
      }
    } else {
      d[size_t(q.part)] = std::min(d[size_t(q.part)], di);
    }
  }
  return d;
}

Eigen::AlignedBox3d BodySdf::bounds() const {
  return Eigen::AlignedBox3d(Vector3d(-0.92, -1.0, -0.25), Vector3d(0.92, 0.80, 0.25));
}

}  // namespace bml::bodies::detail
