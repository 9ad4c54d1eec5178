# sensors: beam tables, scan patterns, calibration import, Embree ray casting, rolling-shutter
# sweeps, noise and artefacts, point frames and range images. No bodies, no MuJoCo.
bml_add_module(sensors
  SOURCES
    src/beam_table.cpp
    src/sensor_model.cpp
    src/builtin_sensors.cpp
    src/calibration.cpp
    src/ouster_metadata.cpp
    src/velodyne_calibration.cpp
    src/hesai_calibration.cpp
    src/sensor_spec.cpp
    src/firing_schedule.cpp
    src/triangle_mesh.cpp
    src/ray_caster.cpp
    src/noise_model.cpp
    src/sweep.cpp
    src/point_frame.cpp
    src/range_image.cpp
    src/demo_scene.cpp
  PUBLIC_DEPS
    bml::core
    Eigen3::Eigen
  PRIVATE_DEPS
    embree
    TBB::tbb
    nlohmann_json::nlohmann_json
    yaml-cpp)
