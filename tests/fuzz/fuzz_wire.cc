// Fuzz target: every wire decoder (core/wire/wire.h). The first byte picks the decoder, the rest
// is the message. A message that decodes must encode and decode again (the aggregator records
// and republishes what it decoded): anything else aborts.
#include <cstdlib>

#include "core/wire/wire.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

template <typename Decode>
void RoundTrip(const std::string& bytes, Decode decode) {
  std::string why;
  const auto m = decode(bytes, &why);
  if (!m) return;
  if (!decode(birdseye::wire::Encode(*m), &why)) std::abort();  // decoded, re-encoded, refused
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace wire = birdseye::wire;
  if (size == 0) return 0;
  const std::string bytes = birdseye::fuzz::Bytes(data + 1, size - 1);
  switch (data[0] % 11) {
    case 0: RoundTrip(bytes, wire::DecodeZoneFrame); break;
    case 1: RoundTrip(bytes, wire::DecodeNodeStatus); break;
    case 2: RoundTrip(bytes, wire::DecodeWorldState); break;
    case 3: RoundTrip(bytes, wire::DecodeEvent); break;
    case 4: RoundTrip(bytes, wire::DecodeBelief); break;
    case 5: RoundTrip(bytes, wire::DecodePing); break;
    case 6: RoundTrip(bytes, wire::DecodeCameraRequest); break;
    case 7: RoundTrip(bytes, wire::DecodeCameraReply); break;
    case 8: RoundTrip(bytes, wire::DecodePreview); break;
    case 9: RoundTrip(bytes, wire::DecodeSiteRequest); break;
    default: RoundTrip(bytes, wire::DecodeSiteReply); break;
  }
  return 0;
}
