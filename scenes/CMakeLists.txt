# scenes: scene specs (YAML schema), seeded layouts (randomisation), occluder
# meshes (boxes, and assets imported through assimp) and the MuJoCo MJCF of a
# scene. No MuJoCo or Embree is linked here: the MJCF is text, the meshes are
# plain triangle lists for the sensors module.
bml_add_module(scenes
  SOURCES
    src/scene_spec.cpp
    src/layout.cpp
    src/primitives.cpp
    src/mjcf_scene.cpp
    src/mesh_asset.cpp
    src/terrain.cpp
    src/rig.cpp
  PUBLIC_DEPS
    bml::core
    bml::bodies
    bml::sensors
    Eigen3::Eigen
  PRIVATE_DEPS
    assimp::assimp)
