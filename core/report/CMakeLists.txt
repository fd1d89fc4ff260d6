birdseye_add_library(birdseye_report SOURCES figures.cc table.cc DEPS opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)
birdseye_add_test(report/figures_test SOURCES figures_test.cc DEPS birdseye_report)
birdseye_add_test(report/table_test SOURCES table_test.cc DEPS birdseye_report)
