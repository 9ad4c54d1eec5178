# bodies: the SMPL-convention body model (open procedural body, official SMPL
# npz, MakeHuman), skinning, shape space, MJCF humanoid, and motion sources
# (procedural library, BVH retargeting, AMASS npz).
bml_add_module(bodies
  SOURCES
    src/body_model.cpp
    src/skinning.cpp
    src/shape_space.cpp
    src/body_sdf.cpp
    src/marching_tetrahedra.cpp
    src/open_body.cpp
    src/joint_regressor.cpp
    src/smpl_npz_body.cpp
    src/makehuman_body.cpp
    src/mjcf_humanoid.cpp
    src/motion_clip.cpp
    src/heading.cpp
    src/bvh_reader.cpp
    src/retarget.cpp
    src/amass_reader.cpp
    src/procedural_motion.cpp
    src/procedural_actions.cpp
    src/procedural_legs.cpp
  PUBLIC_DEPS
    bml::core
    Eigen3::Eigen
  PRIVATE_DEPS
    TBB::tbb
    nlohmann_json::nlohmann_json
    assimp::assimp)

# The differentiable LibTorch FK/LBS, kept apart so bodies stays free of LibTorch.
bml_add_module(bodies_torch DIR ${CMAKE_CURRENT_SOURCE_DIR}/torch
  SOURCES
    torch/src/torch_body.cpp
  PUBLIC_DEPS
    bml::bodies
    bml_torch)
