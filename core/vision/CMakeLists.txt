birdseye_add_library(birdseye_vision
  SOURCES tag_detector.cc corner_refiner.cc registration.cc lens_refinement.cc tag_mapper.cc zone.cc
  DEPS birdseye_field birdseye_geometry opencv_core
  PRIVATE_DEPS birdseye_util apriltag::apriltag apriltag::apriltag-utils opencv_imgproc opencv_calib3d)
birdseye_add_test(vision/tag_mapper_test SOURCES tag_mapper_test.cc DEPS birdseye_vision)
birdseye_add_test(vision/registration_test SOURCES registration_test.cc DEPS birdseye_vision)
birdseye_add_test(vision/lens_refinement_test SOURCES lens_refinement_test.cc DEPS birdseye_vision)
birdseye_add_test(vision/zone_test SOURCES zone_test.cc DEPS birdseye_vision)
birdseye_add_test(vision/corner_refiner_test SOURCES corner_refiner_test.cc DEPS birdseye_vision LABELS golden)
birdseye_add_test(vision/options_test SOURCES options_test.cc DEPS birdseye_pipeline)
