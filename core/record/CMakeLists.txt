birdseye_add_library(birdseye_record SOURCES mcap.cc recorder.cc log_reader.cc PRIVATE_DEPS birdseye_util ZLIB::ZLIB)
birdseye_add_test(record/mcap_test SOURCES mcap_test.cc DEPS birdseye_record)
birdseye_add_test(record/recorder_test SOURCES recorder_test.cc DEPS birdseye_record)
