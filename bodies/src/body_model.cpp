#include "bml/bodies/body_model.hpp"

#include <system_error>
#include <utility>

#include "bml/core/error.hpp"

namespace bml::bodies {

BodyModel::BodyModel(std::string name, LbsModel lbs) : name_(std::move(name)), lbs_(std::move(lbs)) {}

Vertices BodyModel::rest_vertices(const Eigen::VectorXd& beta) const {
  return shaped_vertices(lbs_, beta);
}

Joints BodyModel::rest_joints(const Eigen::VectorXd& beta) const {
  return regress_joints(lbs_, shaped_vertices(lbs_, beta));
}

PosedBody BodyModel::pose(const Eigen::VectorXd& beta, const Pose& pose, const Eigen::Vector3d& trans) const {
  return Skinner(lbs_, beta).pose(pose, trans);
}

std::vector<PosedBody> BodyModel::pose_sequence(const Eigen::VectorXd& beta, const PoseSequence& poses,
                                                const TransSequence& trans) const {
  return Skinner(lbs_, beta).pose_sequence(poses, trans);
}

std::shared_ptr<const BodyModel> load_body(const std::string& spec) {
  if (spec.empty() || spec == "open") return open_body();
  const std::filesystem::path path(spec);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return load_makehuman(path);
  if (path.extension() == ".npz") return load_smpl_npz(path);
  throw InputError(spec + ": not a body: expected 'open', an SMPL .npz file or a MakeHuman folder");
}

}  // namespace bml::bodies
