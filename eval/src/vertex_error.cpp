#include "vertex_error.hpp"

#include <algorithm>
#include <bml/bodies/body_model.hpp>
#include <bml/bodies/skinning.hpp>
#include <bml/core/config.hpp>
#include <bml/core/error.hpp>
#include <bml/core/npy.hpp>

namespace bml::eval {
namespace fs = std::filesystem;

std::optional<PoseTrack> load_npz_poses(const fs::path& file, Eigen::Index frames) {
  const npy::Archive archive = npy::load_npz(file);
  if (!archive.count("poses")) return std::nullopt;
  const npy::Array& poses = archive.at("poses");
  if (poses.shape.size() != 2 || poses.shape[1] != 72 || static_cast<Eigen::Index>(poses.shape[0]) != frames)
    throw InputError(file.string() + ": poses: expected [" + std::to_string(frames) + ", 72] (one row per frame of joints)");
  PoseTrack t;
  t.poses = poses.as_double(npy::Finite::kRequire);
  if (archive.count("betas")) {
    const std::vector<double> b = archive.at("betas").as_double(npy::Finite::kRequire);
    t.betas = Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(b.size()));
  }
  return t;
}

std::string dataset_body(const fs::path& data) {
  const fs::path file = data / "resolved_config.yaml";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return "open";
  const cfg::Node root = cfg::load_file(file);
  const cfg::Node* scene = root.find("scene");
  const cfg::Node* subject = scene ? scene->find("subject") : nullptr;
  const cfg::Node* body = subject ? subject->find("body") : nullptr;
  return body && body->kind == cfg::Node::Kind::Scalar && !body->scalar.empty() ? body->scalar : "open";
}

JointSequence pose_joints(const PoseTrack& track, const Eigen::VectorXd& shape, const MetricOptions& o,
                          const std::string& default_body) {
  const auto body = bodies::load_body(o.body.empty() ? default_body : o.body);
  const bodies::Joints rest = body->rest_joints(shape.head(std::min<Eigen::Index>(shape.size(), body->num_betas())));
  JointSequence out(track.frames(), 72);
  for (Eigen::Index f = 0; f < track.frames(); ++f) {
    const bodies::Pose pose = Eigen::Map<const bodies::Pose>(&track.poses[static_cast<size_t>(f) * 72]);
    const bodies::Joints j = bodies::posed_joints(rest, pose, Eigen::Vector3d::Zero());
    for (int k = 0; k < 24; ++k) out.row(f).segment<3>(3 * k) = j.row(k);
  }
  return out;
}

bool score_pose_joints(const MetricOptions& o, bool pred_has_poses, bool gt_has_poses, const std::string& origin) {
  if (o.joints_from == "joints") return false;
  if (o.joints_from == "pose" && !(pred_has_poses && gt_has_poses))
    throw InputError(origin + ": joints_from pose needs poses [F, 72] in " +
                     (pred_has_poses ? "the ground truth" : "the prediction") + " (or joints_from: joints)");
  return pred_has_poses && gt_has_poses;
}

Eigen::VectorXd vertex_errors_mm(const PoseTrack& pred, const PoseTrack& gt, const MetricOptions& o,
                                 const std::string& default_body) {
  const auto body = bodies::load_body(o.body.empty() ? default_body : o.body);
  // Betas beyond the body's shape space are dropped.
  const auto shape = [&](const Eigen::VectorXd& b) -> Eigen::VectorXd {
    return b.head(std::min<Eigen::Index>(b.size(), body->num_betas()));
  };
  const bodies::Skinner gt_skin = body->skinner(shape(gt.betas));
  const bodies::Skinner pred_skin = body->skinner(shape(o.betas == "pred" ? pred.betas : gt.betas));
  Eigen::VectorXd errors(gt.frames());
  for (Eigen::Index f = 0; f < gt.frames(); ++f) {
    const bodies::Pose pp = Eigen::Map<const bodies::Pose>(&pred.poses[static_cast<size_t>(f) * 72]);
    const bodies::Pose gp = Eigen::Map<const bodies::Pose>(&gt.poses[static_cast<size_t>(f) * 72]);
    const bodies::Vertices a = pred_skin.pose(pp, Eigen::Vector3d::Zero()).vertices;
    const bodies::Vertices b = gt_skin.pose(gp, Eigen::Vector3d::Zero()).vertices;
    errors[f] = 1000.0 * (a - b).rowwise().norm().mean();
  }
  return errors;
}

}  // namespace bml::eval
