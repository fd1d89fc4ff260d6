# ChArUco boards: OpenCV's aruco module (libopencv-contrib-dev), needed by the tools only.
find_package(OpenCV 4 REQUIRED COMPONENTS aruco)
birdseye_add_library(birdseye_calib
  SOURCES intrinsics.cc zone_calib.cc commands.cc survey.cc view_selector.cc capture.cc
  DEPS birdseye_vision opencv_core
  PRIVATE_DEPS birdseye_camera_client birdseye_service birdseye_util opencv_aruco opencv_calib3d opencv_imgproc opencv_imgcodecs)
add_executable(birdseye-calib main.cc)
target_link_libraries(birdseye-calib PRIVATE birdseye_calib birdseye_util CLI11::CLI11)
birdseye_add_test(calib/intrinsics_test SOURCES intrinsics_test.cc DEPS birdseye_calib birdseye_sim)
birdseye_add_test(calib/commands_test SOURCES commands_test.cc DEPS birdseye_calib)
birdseye_add_test(calib/view_selector_test SOURCES view_selector_test.cc DEPS birdseye_calib birdseye_sim)
birdseye_add_test(calib/capture_test SOURCES capture_test.cc DEPS birdseye_calib birdseye_sim)
birdseye_add_test(calib/zone_calib_test SOURCES zone_calib_test.cc DEPS birdseye_calib birdseye_sim)
birdseye_add_test(calib/survey_test SOURCES survey_test.cc DEPS birdseye_calib)
birdseye_add_test(calib/lens_refinement_test SOURCES lens_refinement_test.cc DEPS birdseye_calib birdseye_sim LABELS golden)
