# sim/ holds two targets: bml_dataset, the on-disk dataset format that capture
# and eval read without linking the simulator (PCL for PCD, OpenEXR, npz), and
# (as [S] lands) bml_sim, the MuJoCo world and the dataset generator.
bml_add_module(dataset DIR ${CMAKE_CURRENT_SOURCE_DIR}/dataset
  SOURCES
    dataset/src/point_cloud.cpp
    dataset/src/pcd_io.cpp
    dataset/src/lzf.cpp
    dataset/src/pcd_header.cpp
    dataset/src/kitti_io.cpp
    dataset/src/exr_io.cpp
  PUBLIC_DEPS
    bml::core
  PRIVATE_DEPS
    bml_pcl
    OpenEXR::OpenEXR)

bml_add_module(sim
  SOURCES
    src/world.cpp
    src/skinned_actor.cpp
    src/subject_tracker.cpp
    src/occlusion_meter.cpp
    src/generator.cpp
    src/human_segmenter.cpp
  PUBLIC_DEPS
    bml::core
    bml::scenes
    bml::sensors
    bml::bodies
    bml::dataset
  PRIVATE_DEPS
    mujoco::mujoco
    bml_pcl
    TBB::tbb
    nlohmann_json::nlohmann_json)
