birdseye_add_library(birdseye_geometry
  SOURCES camera_model.cc camera_io.cc pose.cc polyline.cc trajectory.cc
  DEPS Eigen3::Eigen opencv_core
  PRIVATE_DEPS birdseye_util opencv_calib3d)
birdseye_add_test(geometry/camera_model_test SOURCES camera_model_test.cc DEPS birdseye_geometry)
birdseye_add_test(geometry/camera_io_test SOURCES camera_io_test.cc DEPS birdseye_geometry)
birdseye_add_test(geometry/trajectory_test SOURCES trajectory_test.cc DEPS birdseye_geometry)
