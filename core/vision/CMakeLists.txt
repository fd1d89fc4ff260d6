birdseye_add_library(birdseye_vision
  SOURCES tag_detector.cc corner_refiner.cc registration.cc tag_mapper.cc zone.cc
  DEPS birdseye_field apriltag::apriltag apriltag::apriltag-utils opencv_imgproc opencv_calib3d)
