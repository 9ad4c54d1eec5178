bml_add_test(layout_test.cpp LIBS bml::scenes)
bml_add_test(mjcf_scene_test.cpp LIBS bml::scenes mujoco::mujoco)
bml_add_test(mesh_asset_test.cpp LIBS bml::scenes)
bml_add_test(terrain_test.cpp LIBS bml::scenes)
