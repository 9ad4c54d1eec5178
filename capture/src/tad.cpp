#include "bml/capture/tad.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bml::capture {

std::vector<int> stride_anchors(int frames, int stride) {
  if (frames < 1 || stride < 1) {
    throw std::invalid_argument("stride_anchors: need frames >= 1 and stride >= 1, got " +
                                std::to_string(frames) + " and " + std::to_string(stride));
  }
  if (frames == 1) return {0};
  const int count = std::max(2, (frames + stride - 1) / stride);
  std::vector<int> anchors(count);
  for (int i = 0; i + 1 < count; ++i) anchors[i] = i * stride;
  anchors.back() = frames - 1;
  return anchors;
}

std::vector<int> count_anchors(int frames, int count) {
  if (frames < 1) throw std::invalid_argument("count_anchors: frames must be >= 1");
  if (frames == 1) return {0};
  count = std::clamp(count, 2, frames);
  const int stride = (frames + count - 1) / count;
  std::vector<int> anchors = stride_anchors(frames, stride);
  if (static_cast<int>(anchors.size()) == count) return anchors;
  anchors.resize(count);
  for (int i = 0; i < count; ++i) {
    anchors[i] = static_cast<int>(std::lround(static_cast<double>(i) * (frames - 1) / (count - 1)));
  }
  return anchors;
}

namespace {

// Where a fine control point lives: 0 = anchors, 1 = out-handles, 2 = in-handles.
constexpr int kSources = 3;

}  // namespace

TadPlan::TadPlan(const Eigen::VectorXd& fine_knots, std::vector<int> anchors, const TadOptions& options)
    : fine_knots_(fine_knots), anchors_(std::move(anchors)), options_(options) {
  const int n_fine = static_cast<int>(fine_knots_.size());
  for (size_t i = 0; i < anchors_.size(); ++i) {
    const bool in_range = anchors_[i] >= 0 && anchors_[i] < n_fine;
    const bool increasing = i == 0 || anchors_[i] > anchors_[i - 1];
    if (!in_range || !increasing) {
      throw std::invalid_argument("TadPlan: anchor " + std::to_string(i) + " = " +
                                  std::to_string(anchors_[i]) + " is not an increasing index into " +
                                  std::to_string(n_fine) + " fine knots");
    }
  }
  if (anchors_.empty()) throw std::invalid_argument("TadPlan: no anchors");

  // Per coarse segment: sample bases, their Gram entries and the residual moments' weights
  // on the fine control points.
  for (size_t i = 0; i + 1 < anchors_.size(); ++i) {
    Segment seg;
    seg.first = anchors_[i];
    seg.last = anchors_[i + 1];
    const double t0 = fine_knots_[seg.first];
    seg.h = fine_knots_[seg.last] - t0;
    const int q = options_.frame_samples_only
                      ? seg.last - seg.first
                      : std::max(4, static_cast<int>(std::ceil(options_.samples_per_frame * seg.h - 1e-9)));
    const int span = seg.last - seg.first + 1;
    std::vector<double> w1(kSources * span, 0.0), w2(kSources * span, 0.0);
    auto add = [&](int source, int knot, double weight, double b1, double b2) {
      const int slot = source * span + (knot - seg.first);
      w1[slot] += b1 * weight;
      w2[slot] += b2 * weight;
    };
    seg.s11 = seg.s22 = seg.s12 = 0.0;
    for (int m = 0; m <= q; ++m) {
      const double u = static_cast<double>(m) / q;
      double tau;
      if (options_.frame_samples_only) {
        tau = fine_knots_[seg.first + m];
      } else {
        tau = t0 + u * seg.h;
      }
      const double uc = (tau - t0) / seg.h;
      const Eigen::Vector4d cb = bernstein(uc);
      seg.s11 += cb[1] * cb[1];
      seg.s22 += cb[2] * cb[2];
      seg.s12 += cb[1] * cb[2];
      // Fine sample Y_m on fine segment j, minus the anchor part of the coarse model.
      SegmentPoint at = locate(fine_knots_, tau);
      int j = std::clamp(at.segment, seg.first, seg.last - 1);
      const double uf = (tau - fine_knots_[j]) / (fine_knots_[j + 1] - fine_knots_[j]);
      const Eigen::Vector4d fb = bernstein(uf);
      add(0, j, fb[0], cb[1], cb[2]);
      add(1, j, fb[1], cb[1], cb[2]);
      add(2, j + 1, fb[2], cb[1], cb[2]);
      add(0, j + 1, fb[3], cb[1], cb[2]);
      add(0, seg.first, -(cb[0] + cb[1]), cb[1], cb[2]);
      add(0, seg.last, -(cb[2] + cb[3]), cb[1], cb[2]);
    }
    for (int source = 0; source < kSources; ++source) {
      for (int k = 0; k < span; ++k) {
        const int slot = source * span + k;
        if (w1[slot] != 0.0 || w2[slot] != 0.0) {
          seg.terms.push_back({source, seg.first + k, w1[slot], w2[slot]});
        }
      }
    }
    segments_.push_back(std::move(seg));
  }
}

BezierChain TadPlan::degrade(const BezierChain& fine, TadStats* stats) const {
  const int n_fine = static_cast<int>(fine_knots_.size());
  if (fine.size() != n_fine) {
    throw std::invalid_argument("TadPlan::degrade: chain has " + std::to_string(fine.size()) +
                                " knots, plan has " + std::to_string(n_fine));
  }
  const int coords = fine.coords();
  const int joints = joint_count(fine.anchors);
  const int count = static_cast<int>(anchors_.size());

  BezierChain out;
  out.knots.resize(count);
  out.anchors.resize(count, coords);
  out.in_handles.resize(count, coords);
  out.out_handles.resize(count, coords);

  // Anchors, fine velocities, unit tangents (zero below the threshold) and speeds.
  Trajectory velocity(count, coords), tangent(count, coords);
  Eigen::MatrixXd speed(count, joints);
  for (int i = 0; i < count; ++i) {
    const int f = anchors_[i];
    out.knots[i] = fine_knots_[f];
    out.anchors.row(i) = fine.anchors.row(f);
    // Fine velocity at the anchor, as knot_velocity() without its temporary.
    if (n_fine < 2) {
      velocity.row(i).setZero();
    } else {
      const double h_in = f > 0 ? fine_knots_[f] - fine_knots_[f - 1] : fine_knots_[1] - fine_knots_[0];
      const double h_out = f + 1 < n_fine ? fine_knots_[f + 1] - fine_knots_[f] : h_in;
      velocity.row(i) = (fine.out_handles.row(f) - fine.in_handles.row(f)) * (3.0 / (h_in + h_out));
    }
    for (int k = 0; k < joints; ++k) {
      const auto v = velocity.row(i).segment<3>(3 * k);
      const double norm = v.norm();
      speed(i, k) = norm;
      tangent.row(i).segment<3>(3 * k) =
          norm > options_.zero_tangent ? (v / norm).eval() : Eigen::RowVector3d::Zero();
    }
  }

  const double* sources[kSources] = {fine.anchors.data(), fine.out_handles.data(), fine.in_handles.data()};
  Eigen::RowVectorXd r1(coords), r2(coords);
  TadStats local;
  for (int i = 0; i + 1 < count; ++i) {
    const Segment& seg = segments_[i];
    // Residual moments R1 = sum_m b1 r_m and R2 = sum_m b2 r_m for all coordinates.
    r1.setZero();
    r2.setZero();
    for (const Term& term : seg.terms) {
      const Eigen::Map<const Eigen::RowVectorXd> row(
          sources[term.source] + static_cast<Eigen::Index>(term.knot) * coords, coords);
      r1.noalias() += term.w1 * row;
      r2.noalias() += term.w2 * row;
    }
    const double lambda = options_.ridge * seg.s11;
    const double s11 = seg.s11 + lambda;
    const double s22 = seg.s22 + lambda;
    for (int k = 0; k < joints; ++k) {
      const auto d1 = tangent.row(i).segment<3>(3 * k);
      const auto d2 = tangent.row(i + 1).segment<3>(3 * k);
      const bool zero1 = speed(i, k) <= options_.zero_tangent;
      const bool zero2 = speed(i + 1, k) <= options_.zero_tangent;
      const double x0 = seg.h * speed(i, k) / 3.0;
      const double y0 = seg.h * speed(i + 1, k) / 3.0;
      const double g1 = d1.dot(r1.segment<3>(3 * k)) + lambda * x0;
      const double g2 = -d2.dot(r2.segment<3>(3 * k)) + lambda * y0;
      const double c = d1.dot(d2);
      ++local.solves;
      double x = 0.0, y = 0.0;
      // Static joint at one or both ends: solve the remaining arm in 1-D.
      if (zero1 || zero2) {
        ++local.zero_tangent;
        if (!zero1 && s11 > 0.0) x = g1 / s11;
        if (!zero2 && s22 > 0.0) y = g2 / s22;
      } else {
        const double det = s11 * s22 - c * c * seg.s12 * seg.s12;
        if (det <= options_.det_tolerance * s11 * s22) {
          ++local.singular;
          x = x0;
          y = y0;
        } else {
          x = (s22 * g1 + c * seg.s12 * g2) / det;
          y = (s11 * g2 + c * seg.s12 * g1) / det;
        }
      }
      // Negative arms: counted; clamped to 0 with the other arm re-solved when asked.
      if (x < 0.0 || y < 0.0) {
        ++local.negative_arms;
        if (options_.clamp_negative_arms) {
          if (x < 0.0 && y < 0.0) {
            x = y = 0.0;
          } else if (x < 0.0) {
            x = 0.0;
            y = zero2 || s22 <= 0.0 ? 0.0 : std::max(0.0, g2 / s22);
          } else {
            y = 0.0;
            x = zero1 || s11 <= 0.0 ? 0.0 : std::max(0.0, g1 / s11);
          }
        }
      }
      out.out_handles.row(i).segment<3>(3 * k) = out.anchors.row(i).segment<3>(3 * k) + x * d1;
      out.in_handles.row(i + 1).segment<3>(3 * k) = out.anchors.row(i + 1).segment<3>(3 * k) - y * d2;
    }
  }

  // Unused end handles continue the fine velocity: J -/+ (h_adj / 3) v.
  const double h_first = count > 1 ? out.knots[1] - out.knots[0] : 0.0;
  const double h_last = count > 1 ? out.knots[count - 1] - out.knots[count - 2] : 0.0;
  out.in_handles.row(0) = out.anchors.row(0) - (h_first / 3.0) * velocity.row(0);
  out.out_handles.row(count - 1) = out.anchors.row(count - 1) + (h_last / 3.0) * velocity.row(count - 1);
  if (stats) {
    stats->solves += local.solves;
    stats->zero_tangent += local.zero_tangent;
    stats->singular += local.singular;
    stats->negative_arms += local.negative_arms;
  }
  return out;
}

BezierChain tad_degrade(const BezierChain& fine, const std::vector<int>& anchors, const TadOptions& options,
                        TadStats* stats) {
  return TadPlan(fine.knots, anchors, options).degrade(fine, stats);
}

}  // namespace bml::capture
