// Fuzz target: an image file's bytes as the node's images: source decodes them
// (node::DecodeFrameImage).
#include <unistd.h>

#include <cstdlib>

#include "node/source.h"
#include "tests/fuzz/fuzz_input.h"

// OpenCV refuses images of more than OPENCV_IO_MAX_IMAGE_PIXELS (default 2^30) before
// decoding; 2^30 gray bytes is above the fuzzer's memory limit, so the limit here is a 4096 x
// 4096 image: a header claiming more is refused, the decoders below that are fuzzed. OpenCV reads
// the variable once, when it is loaded, so the process starts again with it set.
extern "C" int LLVMFuzzerInitialize(int*, char*** argv) {
  if (getenv("OPENCV_IO_MAX_IMAGE_PIXELS") == nullptr) {
    setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "16777216", 1);
    execv("/proc/self/exe", *argv);  // returns only when it failed: fuzz on with the default
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const cv::Mat gray = birdseye::node::DecodeFrameImage(birdseye::fuzz::Bytes(data, size));
  if (!gray.empty() && gray.type() != CV_8UC1) std::abort();  // the pipeline takes 8-bit gray only
  return 0;
}
