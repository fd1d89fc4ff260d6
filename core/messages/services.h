#pragma once
// The request/reply services between the programs (see proto/birdseye.proto): the node's camera
// service (`birdseye-node --serve`: CameraRequest/CameraReply on a REP socket, Preview on a PUB
// socket at the next port) and the aggregator's site service (`birdseye-aggregator --site`:
// SiteRequest/SiteReply). Plain structs; core/wire turns them into bytes.
#include <cstdint>
#include <string>
#include <vector>

namespace birdseye::messages {

// A tag's outline on a frame: raw (distorted) pixels of the full-size image.
struct TagOutline {
  int tag = 0;
  std::vector<double> corners_px;  // u0 v0 .. u3 v3, libapriltag order (8 numbers)
  bool robot = false;              // a robot's tag; else a floor, landmark or unknown tag
  bool operator==(const TagOutline&) const = default;
};

struct CameraRequest {
  enum class What { kFrame, kZone };
  What what = What::kFrame;
  uint64_t after_seq = 0;    // kFrame: a frame with seq > after_seq (0: the newest)
  uint32_t timeout_ms = 0;   // kFrame: longest wait for such a frame, ms
  bool operator==(const CameraRequest&) const = default;
};

struct CameraReply {
  std::string node_id;
  std::string error;         // why the request failed; "" success
  uint64_t seq = 0;          // kFrame
  int64_t t_capture_ns = 0;  // kFrame: node clock
  uint32_t image_width = 0, image_height = 0;  // the camera's image size, px
  std::string png;           // kFrame: the raw frame, lossless PNG bytes
  std::string zone_yaml;     // kZone: the zone file's text ("" camera-only)
  std::string field_yaml;    // kZone: the field layout's text
  bool operator==(const CameraReply&) const = default;
};

// A low-rate preview of a node's camera, topic "birdseye/preview".
struct Preview {
  std::string node_id;
  uint64_t seq = 0;
  int64_t t_capture_ns = 0;                    // node clock
  uint32_t image_width = 0, image_height = 0;  // the camera's full size, px (the JPEG may be smaller)
  std::string jpeg;                            // JPEG bytes
  std::vector<TagOutline> tags;                // every tag detected on this frame
  bool operator==(const Preview&) const = default;
};

// One file of a site folder.
struct SiteFile {
  std::string path;     // site-relative: "field.yaml", "zones/zone3.yaml"
  std::string content;  // the file's bytes
  bool operator==(const SiteFile&) const = default;
};

struct SiteRequest {
  std::string node_id;
  std::string have_revision;  // the revision the node runs ("" none)
  bool operator==(const SiteRequest&) const = default;
};

struct SiteReply {
  std::string revision;  // digest of the files for this node
  std::string error;     // "no zones/zone7.yaml in SITE"; "" success
  bool unchanged = false;  // have_revision is current: files empty
  std::vector<SiteFile> files;
  bool operator==(const SiteReply&) const = default;
};

}  // namespace birdseye::messages
