// Cross-checks the strict BVH reader against assimp's BVH importer on real CMU files:
// same joints, frame count, frame rate, and joint positions at sampled frames.
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <functional>
#include <map>
#include <string>

#include "bml/bodies/bvh.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace {

Eigen::Affine3d to_eigen(const aiVector3D& p, const aiQuaternion& q) {
  Eigen::Affine3d m = Eigen::Affine3d::Identity();
  m.translate(Eigen::Vector3d(p.x, p.y, p.z));
  m.rotate(Eigen::Quaterniond(q.w, q.x, q.y, q.z));
  return m;
}

// Global joint positions of frame t from assimp's node tree and animation keys.
std::map<std::string, Eigen::Vector3d> assimp_positions(const aiScene* scene, unsigned t) {
  const aiAnimation* anim = scene->mAnimations[0];
  std::map<std::string, const aiNodeAnim*> channels;
  for (unsigned i = 0; i < anim->mNumChannels; ++i)
    channels[anim->mChannels[i]->mNodeName.C_Str()] = anim->mChannels[i];
  std::map<std::string, Eigen::Vector3d> out;
  std::function<void(const aiNode*, const Eigen::Affine3d&)> walk = [&](const aiNode* n,
                                                                        const Eigen::Affine3d& parent) {
    Eigen::Affine3d local;
    auto it = channels.find(n->mName.C_Str());
    if (it != channels.end()) {
      const aiNodeAnim* c = it->second;
      local = to_eigen(c->mPositionKeys[std::min(t, c->mNumPositionKeys - 1)].mValue,
                       c->mRotationKeys[std::min(t, c->mNumRotationKeys - 1)].mValue);
    } else {
      const aiMatrix4x4& m = n->mTransformation;
      local.matrix() << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, 0, 0, 0, 1;
    }
    const Eigen::Affine3d global = parent * local;
    out[n->mName.C_Str()] = global.translation();
    for (unsigned i = 0; i < n->mNumChildren; ++i) walk(n->mChildren[i], global);
  };
  walk(scene->mRootNode, Eigen::Affine3d::Identity());
  return out;
}

TEST(BvhAssimp, StrictReaderAgreesWithAssimp) {
  BML_REQUIRE_SHARED(dir, "mocap/cmu");
  for (const char* file : {"131_01.bvh", "16_27.bvh"}) {
    SCOPED_TRACE(file);
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile((dir / file).string(), 0);
    ASSERT_NE(scene, nullptr) << importer.GetErrorString();
    ASSERT_EQ(scene->mNumAnimations, 1u);
    const bml::bodies::BvhMotion m = bml::bodies::load_bvh(dir / file);
    const aiAnimation* anim = scene->mAnimations[0];
    EXPECT_EQ(anim->mNumChannels, m.joints.size());
    EXPECT_NEAR(anim->mTicksPerSecond, 1.0 / m.frame_time, 1e-3);
    EXPECT_EQ(anim->mChannels[0]->mNumRotationKeys, static_cast<unsigned>(m.num_frames()));
    for (int t : {0, 1, m.num_frames() / 2, m.num_frames() - 1}) {
      const auto theirs = assimp_positions(scene, static_cast<unsigned>(t));
      const auto ours = m.pose(t);
      for (size_t j = 0; j < m.joints.size(); ++j) {
        auto it = theirs.find(m.joints[j].name);
        ASSERT_NE(it, theirs.end()) << m.joints[j].name;
        EXPECT_LT((it->second - ours.position[j]).norm(), 1e-3) << m.joints[j].name << " frame " << t;
      }
    }
  }
}

}  // namespace
