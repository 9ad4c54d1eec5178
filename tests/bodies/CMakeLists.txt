bml_add_test(frames_test.cpp LIBS bml::bodies)
bml_add_test(skinning_test.cpp LIBS bml::bodies)
bml_add_test(open_body_test.cpp LIBS bml::bodies)
bml_add_test(shape_space_test.cpp LIBS bml::bodies)
bml_add_test(smpl_npz_body_test.cpp LIBS bml::bodies)
bml_add_test(makehuman_body_test.cpp LIBS bml::bodies)
# MuJoCo is linked into this test only: bodies itself writes MJCF text.
bml_add_test(mjcf_humanoid_test.cpp LIBS bml::bodies mujoco::mujoco)
bml_add_test(torch_body_test.cpp LIBS bml::bodies_torch)

bml_add_test(motion_clip_test.cpp LIBS bml::bodies)
bml_add_test(heading_test.cpp LIBS bml::bodies)
bml_add_test(bvh_reader_test.cpp LIBS bml::bodies)
# assimp is linked for the test that cross-checks the BVH reader against it.
bml_add_test(bvh_assimp_test.cpp LIBS bml::bodies assimp::assimp)
bml_add_test(retarget_test.cpp LIBS bml::bodies)
bml_add_test(amass_reader_test.cpp LIBS bml::bodies)
bml_add_test(procedural_motion_test.cpp LIBS bml::bodies)
