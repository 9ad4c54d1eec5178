#include "bml/capture/levels.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include "bml/capture/resample.hpp"

namespace bml::capture {

LevelBuilder::LevelBuilder(LevelSchedule schedule) : schedule_(std::move(schedule)) {
  const auto& strides = schedule_.strides;
  if (schedule_.frames < 2 || strides.empty()) {
    throw std::invalid_argument("LevelSchedule: need frames >= 2 and at least one stride");
  }
  for (size_t l = 0; l < strides.size(); ++l) {
    if (strides[l] < 1 || (l > 0 && strides[l] >= strides[l - 1])) {
      throw std::invalid_argument(
          "LevelSchedule: strides must be >= 1 and strictly decreasing "
          "(level " +
          std::to_string(l) + " has stride " + std::to_string(strides[l]) + ")");
    }
  }
  const Eigen::VectorXd fine_knots = frame_knots(schedule_.frames);
  for (int stride : strides) {
    plans_.emplace_back(fine_knots, stride_anchors(schedule_.frames, stride), schedule_.tad);
    const auto& anchors = plans_.back().anchors();
    Eigen::VectorXd knots(anchors.size());
    for (size_t i = 0; i < anchors.size(); ++i) knots[i] = fine_knots[anchors[i]];
    knots_.push_back(knots);
  }
  for (size_t l = 0; l + 1 < knots_.size(); ++l) {
    resample_.push_back(resample_matrix(knots_[l], knots_[l + 1]));
  }
  if (schedule_.fit == CoarseFit::kDct) coarse_ = make_representation("dct");
  if (schedule_.fit == CoarseFit::kBspline) coarse_ = make_representation("bspline");
}

std::vector<BezierChain> LevelBuilder::chains(const Trajectory& window, TadStats* stats) const {
  if (window.rows() != schedule_.frames) {
    throw std::invalid_argument("LevelBuilder: window has " + std::to_string(window.rows()) +
                                " frames, schedule expects " + std::to_string(schedule_.frames));
  }
  BezierChain fine = fit_natural_chain(window);
  std::vector<BezierChain> out(plans_.size());
  // The anchors' frames of level l.
  const auto at_anchors = [&](size_t l) {
    const auto& anchors = plans_[l].anchors();
    Trajectory p(static_cast<Eigen::Index>(anchors.size()), window.cols());
    for (size_t i = 0; i < anchors.size(); ++i) p.row(static_cast<Eigen::Index>(i)) = window.row(anchors[i]);
    return p;
  };
  // Stride 1 is the fine chain itself (but for linear keyframes); it is moved in last, after the
  // coarser levels used it.
  int fine_level = -1;
  for (size_t l = 0; l < plans_.size(); ++l) {
    if (schedule_.fit == CoarseFit::kLinear) {
      out[l] = linear_chain(knots_[l], at_anchors(l));
    } else if (schedule_.strides[l] == 1) {
      fine_level = static_cast<int>(l);
    } else if (schedule_.fit == CoarseFit::kNatural) {
      out[l] = fit_natural_chain(knots_[l], at_anchors(l));
    } else if (coarse_) {
      // The reconstruction with the level's budget, and its velocity from the spline through its frames.
      const auto& anchors = plans_[l].anchors();
      const Trajectory r = coarse_->reconstruct(window, static_cast<int>(anchors.size()));
      const Trajectory v = evaluate(fit_natural_chain(r), knots_[l], Derivative::kVelocity);
      Trajectory p(static_cast<Eigen::Index>(anchors.size()), window.cols());
      for (size_t i = 0; i < anchors.size(); ++i) p.row(static_cast<Eigen::Index>(i)) = r.row(anchors[i]);
      out[l] = hermite_chain(knots_[l], p, v);
    } else {
      out[l] = plans_[l].degrade(fine, stats);
    }
  }
  if (fine_level >= 0) out[fine_level] = std::move(fine);
  return out;
}

std::vector<Trajectory> LevelBuilder::targets(const Trajectory& window, TadStats* stats) const {
  std::vector<Trajectory> out;
  for (const BezierChain& chain : chains(window, stats)) {
    out.push_back(pack_level(chain, schedule_.handles_as_offsets));
  }
  return out;
}

BezierChain linear_chain(const Eigen::VectorXd& knots, const Trajectory& points) {
  if (knots.size() != points.rows() || knots.size() < 1)
    throw std::invalid_argument("linear_chain: need one point per knot");
  BezierChain c{knots, points, points, points};
  const Eigen::Index n = knots.size();
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const auto third = (points.row(i + 1) - points.row(i)) / 3.0;
    c.out_handles.row(i) = points.row(i) + third;
    c.in_handles.row(i + 1) = points.row(i + 1) - third;
  }
  if (n > 1) {
    c.in_handles.row(0) = points.row(0) - (points.row(1) - points.row(0)) / 3.0;
    c.out_handles.row(n - 1) = points.row(n - 1) + (points.row(n - 1) - points.row(n - 2)) / 3.0;
  }
  return c;
}

Trajectory pack_level(const BezierChain& chain, bool offsets) {
  const int joints = joint_count(chain.anchors);
  Trajectory packed(chain.size(), 9 * joints);
  for (int i = 0; i < chain.size(); ++i) {
    for (int k = 0; k < joints; ++k) {
      const auto j = chain.anchors.row(i).segment<3>(3 * k);
      auto out = packed.row(i).segment<9>(9 * k);
      out.segment<3>(0) = j;
      out.segment<3>(3) = chain.in_handles.row(i).segment<3>(3 * k);
      out.segment<3>(6) = chain.out_handles.row(i).segment<3>(3 * k);
      if (offsets) {
        out.segment<3>(3) -= j;
        out.segment<3>(6) -= j;
      }
    }
  }
  return packed;
}

BezierChain unpack_level(const Eigen::VectorXd& knots, const Trajectory& packed, bool offsets) {
  if (packed.rows() != knots.size() || packed.cols() % 9 != 0) {
    throw std::invalid_argument("unpack_level: " + std::to_string(packed.rows()) + "x" +
                                std::to_string(packed.cols()) + " is not " + std::to_string(knots.size()) +
                                " x 9K");
  }
  const int joints = static_cast<int>(packed.cols() / 9);
  BezierChain chain;
  chain.knots = knots;
  chain.anchors.resize(knots.size(), 3 * joints);
  chain.in_handles.resize(knots.size(), 3 * joints);
  chain.out_handles.resize(knots.size(), 3 * joints);
  for (int i = 0; i < chain.size(); ++i) {
    for (int k = 0; k < joints; ++k) {
      const auto in = packed.row(i).segment<9>(9 * k);
      const Eigen::RowVector3d j = in.segment<3>(0);
      const Eigen::RowVector3d base = offsets ? j : Eigen::RowVector3d(0.0, 0.0, 0.0);
      chain.anchors.row(i).segment<3>(3 * k) = j;
      chain.in_handles.row(i).segment<3>(3 * k) = in.segment<3>(3) + base;
      chain.out_handles.row(i).segment<3>(3 * k) = in.segment<3>(6) + base;
    }
  }
  return chain;
}

Trajectory end_handle_mask(int anchors, int joints) {
  Trajectory mask = Trajectory::Ones(anchors, 9 * joints);
  for (int k = 0; k < joints && anchors > 0; ++k) {
    mask.row(0).segment<3>(9 * k + 3).setZero();
    mask.row(anchors - 1).segment<3>(9 * k + 6).setZero();
  }
  return mask;
}

BezierChain hermite_chain(const Eigen::VectorXd& knots, const Trajectory& points, const Trajectory& velocity) {
  const Eigen::Index n = knots.size();
  if (points.rows() != n || velocity.rows() != n || velocity.cols() != points.cols() || n < 2)
    throw std::invalid_argument("hermite_chain: need two or more knots, one point and one velocity per knot");
  BezierChain c{knots, points, points, points};
  for (Eigen::Index i = 0; i < n; ++i) {
    const double before = i > 0 ? knots[i] - knots[i - 1] : knots[1] - knots[0];
    const double after = i + 1 < n ? knots[i + 1] - knots[i] : knots[n - 1] - knots[n - 2];
    c.in_handles.row(i) = points.row(i) - (before / 3.0) * velocity.row(i);
    c.out_handles.row(i) = points.row(i) + (after / 3.0) * velocity.row(i);
  }
  return c;
}

}  // namespace bml::capture
