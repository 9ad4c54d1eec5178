#pragma once
// The body model: one interface, SMPL's conventions (24 joints, poses[T, 72]
// axis-angle in parent frames + root translation, shape vector beta, a mesh
// with skin weights, per-vertex body parts and a joint regressor), behind
// which sit three bodies:
//  - open_body(): our own procedural template and shape space (shape_space.hpp);
//  - load_smpl_npz(): the official SMPL model when the user has it (pose
//    blend shapes included);
//  - load_makehuman(): the CC0 MakeHuman mesh with its CMU rig mapped onto the
//    24 joints (no shape space), to compare against a sculpted surface.
// Every mesh is in the SMPL body frame (frames.hpp converts to the world).
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bml/bodies/skinning.hpp"

namespace bml::bodies {

class BodyModel {
 public:
  BodyModel(std::string name, LbsModel lbs);

  // "open", "smpl" or "makehuman" plus a detail (e.g. the file).
  const std::string& name() const { return name_; }
  int num_vertices() const { return lbs_.num_vertices(); }
  int num_faces() const { return static_cast<int>(lbs_.faces.rows()); }
  // Length of the shape vector (0 for a model without a shape space).
  int num_betas() const { return lbs_.num_betas(); }
  const Faces& faces() const { return lbs_.faces; }
  const std::vector<int>& parts() const { return lbs_.parts; }
  const SparseRows& weights() const { return lbs_.weights; }
  const LbsModel& lbs() const { return lbs_; }

  // Rest-pose mesh and joints of a shape (beta may be shorter than num_betas;
  // longer only with zeros beyond it).
  Vertices rest_vertices(const Eigen::VectorXd& beta) const;
  Joints rest_joints(const Eigen::VectorXd& beta) const;
  // One posed body: pose is 72 axis-angle values, trans the root translation.
  PosedBody pose(const Eigen::VectorXd& beta, const Pose& pose,
                 const Eigen::Vector3d& trans = Eigen::Vector3d::Zero()) const;
  // A whole sequence, threaded over frames.
  std::vector<PosedBody> pose_sequence(const Eigen::VectorXd& beta, const PoseSequence& poses,
                                       const TransSequence& trans) const;
  // The skinner for one shape, to pose many frames of the same body (it refers
  // to this model, which must outlive it).
  Skinner skinner(const Eigen::VectorXd& beta) const { return Skinner(lbs_, beta); }

 private:
  std::string name_;
  LbsModel lbs_;
};

// The open procedural body (built once per process, then shared).
std::shared_ptr<const BodyModel> open_body();

// An official SMPL model file in .npz layout: v_template (V,3), shapedirs
// (V,3,B), posedirs (V,3,207), J_regressor (24,V), weights (V,24),
// kintree_table (2,24), f (F,3). InputError naming the file and array on any
// missing array, bad shape, non-finite value or wrong kinematic tree.
std::shared_ptr<const BodyModel> load_smpl_npz(const std::filesystem::path& path);

// The MakeHuman hm08 base mesh from a folder laid out like
// shared/data/body/makehuman (3dobjs/base.obj group "body",
// rigs/standard/rig.cmu_mb.json, rigs/standard/weights.cmu_mb.json): the CMU
// bones' weights summed onto the 24 joints (at most four per vertex), arms
// raised from MakeHuman's A-pose into SMPL's T-pose, pelvis joint at the
// origin. It has no shape space (num_betas() == 0).
std::shared_ptr<const BodyModel> load_makehuman(const std::filesystem::path& folder);

// A body chosen by a spec: "open", a path to an SMPL .npz, or a MakeHuman folder.
std::shared_ptr<const BodyModel> load_body(const std::string& spec);

}  // namespace bml::bodies
