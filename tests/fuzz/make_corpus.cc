// Writes the generated part of the seed corpus (tests/fuzz/corpus/): wire messages of every
// kind, small MCAP recordings (each compression, a crashed one), small images in every format the
// node reads, camera files of both formats, a scene and a world file. The hand-written seeds
// (field, zone, positions, trajectory) sit beside them. Run from the repository root after a
// change of the formats, then commit what changed:
//   build/tests/fuzz/fuzz_make_corpus tests/fuzz/corpus
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/geometry/camera_io.h"
#include "core/record/mcap.h"
#include "core/wire/wire.h"
#include "sim/scene.h"
#include "sim/world.h"

namespace {

namespace fs = std::filesystem;
using namespace birdseye;

void Write(const fs::path& path, const std::string& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
}

messages::Detection Detection(int tag) {
  messages::Detection d;
  d.tag = tag;
  d.robot = "r" + std::to_string(tag);
  for (int k = 0; k < 4; ++k) d.corners_px[k] = Eigen::Vector2d(100 + 20 * (k % 2), 200 + 20 * (k / 2));
  d.decision_margin = 80;
  d.x = 1.5;
  d.y = 2.5;
  d.yaw = 0.3;
  d.cov_xy << 1e-6, 0, 0, 1e-6;
  d.yaw_var = 1e-4;
  d.tag_height = 0.1;
  return d;
}

// One file per wire decoder: the byte that picks it (fuzz_wire.cc), then the message.
void WireSeeds(const fs::path& dir) {
  auto put = [&](int decoder, const std::string& name, const std::string& bytes) {
    Write(dir / name, std::string(1, static_cast<char>(decoder)) + bytes);
  };
  messages::ZoneFrame f;
  f.node_id = "zone1";
  f.seq = 7;
  f.t_capture_ns = 1'700'000'000'000'000'000;
  f.t_sent_ns = f.t_capture_ns + 5'000'000;
  f.image_width = 1280;
  f.image_height = 720;
  f.detections = {Detection(100), Detection(101)};
  f.known_tags = {1, 2, 3};
  put(0, "frame", wire::Encode(f));
  messages::NodeStatus s;
  s.node_id = "zone1";
  s.fps = 30;
  s.frames = 100;
  s.camera_state = messages::CameraState::kOk;
  s.clock_offset_ns = -1000;
  s.version = "birdseye-node 0.1.0";
  put(1, "status", wire::Encode(s));
  messages::WorldState w;
  w.t_ns = 5'000'000'000;
  w.seq = 3;
  messages::Track t;
  t.robot = "r1";
  t.tag = 100;
  t.x = 1;
  t.zones = {"zone1"};
  w.tracks = {t};
  w.zones = {{"zone1", true, 30, 4'000'000'000, 10, "abc", 7, 12.5, 0.4, true, 1, 2, 0.5, ""}};
  put(2, "world", wire::Encode(w));
  put(3, "event", wire::Encode(messages::Event{9'000'000'001, messages::EventKind::kRegionLeave, "r1", "left", "parking", 2.5}));
  messages::Belief b;
  b.robot = "r1";
  b.t_ns = 123456789;
  b.has_pose = true;
  b.x = 1;
  b.objects = {{"ball", 0.1, 0.2}};
  put(4, "belief", wire::Encode(b));
  put(5, "ping", wire::Encode(wire::Ping{"zone1", 5, 100, 200, 300}));
  put(6, "camera_request", wire::Encode(messages::CameraRequest{messages::CameraRequest::What::kFrame, 3, 500}));
  put(7, "camera_reply", wire::Encode(messages::CameraReply{"zone1", "", 4, 1000, 64, 48, "PNG", "name: zone1\n", "units: m\n"}));
  put(8, "preview", wire::Encode(messages::Preview{"zone1", 4, 1000, 64, 48, "JPEG", {{100, {1, 2, 3, 4, 5, 6, 7, 8}, true}}}));
  put(9, "site_request", wire::Encode(messages::SiteRequest{"zone1", "abc"}));
  put(10, "site_reply", wire::Encode(messages::SiteReply{"def", "", false, {{"field.yaml", "units: m\n"}, {"zones/zone1.yaml", "name: zone1\n"}}}));
}

void McapSeeds(const fs::path& dir) {
  fs::create_directories(dir);
  for (const auto compression : {record::Compression::kNone, record::Compression::kZstd, record::Compression::kLz4}) {
    record::McapWriterOptions o;
    o.compression = compression;
    o.chunk_seconds = 0.05;
    const fs::path path = dir / ("recording_" + record::FlagName(compression) + ".mcap");
    record::McapWriter writer(o);
    std::string why;
    if (!writer.Open(path.string(), &why)) {
      std::fprintf(stderr, "make_corpus: %s\n", why.c_str());
      std::exit(1);
    }
    const uint16_t schema = writer.AddSchema("birdseye.v1.Belief", "protobuf", "schema");
    const uint16_t channel = writer.AddChannel(schema, wire::kTopicBelief, "protobuf");
    for (int i = 0; i < 6; ++i) {
      messages::Belief b;
      b.robot = "r1";
      b.t_ns = 1000 + i;
      b.x = i;
      writer.Write(channel, 40'000'000ull * i, 40'000'000ull * i, wire::Encode(b));
    }
    writer.Close();
  }
  // A recording cut short, as a killed recorder leaves it.
  std::ifstream in(dir / "recording_none.mcap", std::ios::binary);
  const std::string whole((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Write(dir / "crashed.mcap", whole.substr(0, whole.size() * 2 / 3));
}

void ImageSeeds(const fs::path& dir) {
  cv::Mat gray(24, 32, CV_8UC1), color(12, 16, CV_8UC3, cv::Scalar(10, 100, 200));
  for (int r = 0; r < gray.rows; ++r) {
    for (int c = 0; c < gray.cols; ++c) gray.at<uint8_t>(r, c) = static_cast<uint8_t>(r * 8 + c);
  }
  auto put = [&](const std::string& name, const cv::Mat& m) {
    std::vector<uint8_t> bytes;
    cv::imencode(fs::path(name).extension().string(), m, bytes);
    Write(dir / name, std::string(bytes.begin(), bytes.end()));
  };
  for (const char* name : {"gray.png", "gray.jpg", "gray.bmp", "gray.pgm", "gray.tiff"}) put(name, gray);
  for (const char* name : {"color.png", "color.jpg", "color.ppm"}) put(name, color);
  cv::Mat deep;
  gray.convertTo(deep, CV_16UC1, 256);
  put("gray16.png", deep);
}

void CameraSeeds(const fs::path& dir) {
  fs::create_directories(dir);
  geometry::CameraModel pinhole;
  pinhole.width = 1280;
  pinhole.height = 720;
  pinhole.fx = pinhole.fy = 900;
  pinhole.cx = 640;
  pinhole.cy = 360;
  pinhole.distortion = {-0.1, 0.05, 0.001, -0.001, 0.01};
  geometry::SaveCamera((dir / "opencv.yaml").string(), pinhole, geometry::CameraFileFormat::kOpenCv);
  geometry::SaveCamera((dir / "ros.yaml").string(), pinhole, geometry::CameraFileFormat::kRos);
  geometry::CameraModel fisheye = pinhole;
  fisheye.model = geometry::LensModel::kFisheye;
  fisheye.distortion = {0.01, -0.002, 0.001, 0};
  geometry::SaveCamera((dir / "fisheye.yaml").string(), fisheye, geometry::CameraFileFormat::kOpenCv);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (tests/fuzz/corpus)\n", argv[0]);
    return 2;
  }
  const fs::path out = argv[1];
  WireSeeds(out / "wire");
  McapSeeds(out / "mcap");
  ImageSeeds(out / "image");
  CameraSeeds(out / "camera");
  fs::create_directories(out / "scene");
  fs::create_directories(out / "world");
  sim::SaveSceneOptions((out / "scene" / "scene.yaml").string(), sim::ZoneSceneOptions{});
  sim::SaveWorldOptions((out / "world" / "world.yaml").string(), sim::WorldOptions{});
  // With a camera knocked mid-run (the bumps lists).
  sim::ZoneSceneOptions bumped_scene;
  bumped_scene.bumps = {{2.0, "", 0.01, 0, 0, 0, 0.5, 1.0}};
  sim::SaveSceneOptions((out / "scene" / "bumped.yaml").string(), bumped_scene);
  sim::WorldOptions bumped_world;
  bumped_world.bumps = {{1.5, "zone2", 0, 0.02, 0, 1.0, 0, 0}};
  sim::SaveWorldOptions((out / "world" / "bumped.yaml").string(), bumped_world);
  std::printf("make_corpus: wrote %s\n", out.string().c_str());
  return 0;
}
