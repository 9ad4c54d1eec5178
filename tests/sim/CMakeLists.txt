bml_add_test(dataset/pcd_io_test.cpp LIBS bml::dataset)
bml_add_test(dataset/exr_io_test.cpp LIBS bml::dataset)
bml_add_test(dataset/kitti_io_test.cpp LIBS bml::dataset)
