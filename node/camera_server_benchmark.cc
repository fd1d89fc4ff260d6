// Detection rate of the node loop (ZonePipeline::Feed + CameraServer::Offer) with nobody using
// the camera service ("none"), while a preview subscriber streams (2 fps, "preview"), and while
// besides a client grabs PNG frames back to back ("grabs"; the client decodes them on this
// machine too, which a laptop would do on its own). Phases alternate so machine drift falls on
// all; prints each phase's fps and the ratios to "none" (aim: >= 0.95).
// Usage: node_camera_server_benchmark [SECONDS_PER_PHASE=4] [ROUNDS=3] [THREADS=1]
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/pipeline/zone_pipeline.h"
#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "node/camera_server.h"
#include "remote/camera_client.h"
#include "sim/scene.h"

int main(int argc, char** argv) {
  using namespace birdseye;
  const double seconds = argc > 1 ? std::atof(argv[1]) : 4;
  const int pairs = argc > 2 ? std::atoi(argv[2]) : 3;
  const int threads = argc > 3 ? std::atoi(argv[3]) : 1;
  sim::ZoneSceneOptions so;
  so.robots = 4;
  so.render.noise_sigma = 1.5;
  so.render.blur_sigma_px = 0.6;
  so.render.supersample = 2;
  const sim::ZoneScene scene = sim::MakeZoneScene(so);
  const sim::ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, so.render);
  std::vector<cv::Mat> frames;
  for (int f = 0; f < 8; ++f) frames.push_back(renderer.Render(sim::RobotsAt(scene, f * 0.4), f));
  vision::Zone zone;
  zone.camera = scene.camera;
  zone.polygon_from_camera = scene.polygon_from_camera;
  pipeline::ZonePipelineOptions po;
  po.detector.threads = threads;
  pipeline::ZonePipeline pipe(zone, scene.layout, po);

  node::CameraServerOptions o;
  o.node_id = "bench";
  std::unique_ptr<node::CameraServer> server;
  std::mt19937 rng(std::random_device{}());
  for (int attempt = 0; attempt < 50 && !server; ++attempt) {
    o.endpoint = "tcp://127.0.0.1:" + std::to_string(30000 + 2 * static_cast<int>(rng() % 10000));
    try {
      server = std::make_unique<node::CameraServer>(o);
    } catch (const util::ConfigError&) {
    }
  }
  if (!server) {
    std::fprintf(stderr, "no free port\n");
    return 1;
  }
  uint64_t seq = 0;
  enum Phase { kNone, kPreview, kGrabs };
  auto run = [&](Phase phase) {
    std::atomic<bool> stop{false};
    std::atomic<uint64_t> grabs{0}, previews{0};
    std::vector<std::thread> helpers;
    if (phase == kGrabs) {
      helpers.emplace_back([&] {
        remote::CameraClient client({server->endpoint(), 5});
        uint64_t after = 0;
        std::string why;
        while (!stop) {
          if (auto f = client.Grab(after, &why)) {
            after = f->seq;
            ++grabs;
          }
        }
      });
    }
    if (phase != kNone) {
      helpers.emplace_back([&] {
        remote::PreviewSubscriber sub(server->endpoint());
        std::string why;
        while (!stop) {
          if (sub.Next(100, &why)) ++previews;
        }
      });
    }
    const int64_t t0 = util::MonotonicNs(), end = t0 + static_cast<int64_t>(seconds * 1e9);
    uint64_t n = 0;
    while (util::MonotonicNs() < end) {
      pipeline::Frame f;
      f.gray = frames[seq % frames.size()];
      f.seq = ++seq;
      f.t_capture_ns = util::WallNs();
      const auto r = pipe.Feed(f);
      server->Offer(f, &r);
      ++n;
    }
    const double fps = n / ((util::MonotonicNs() - t0) * 1e-9);
    stop = true;
    for (auto& t : helpers) t.join();
    std::printf("%-8s %7.2f fps (%llu PNG grabs, %llu previews)\n", phase == kNone ? "none" : phase == kPreview ? "preview" : "grabs",
                fps, static_cast<unsigned long long>(grabs.load()), static_cast<unsigned long long>(previews.load()));
    std::fflush(stdout);
    return fps;
  };
  std::printf("1280x720, %d robots, detector threads %d, %.1f s phases, %d pairs\n", so.robots, threads, seconds, pairs);
  // What one grab costs the node (encode) and the client (decode), per PNG setting.
  for (const auto& [name, params] : std::vector<std::pair<const char*, std::vector<int>>>{
           {"level 1", {cv::IMWRITE_PNG_COMPRESSION, 1}},
           {"level 1 rle", {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE}},
           {"level 1 huffman", {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY}},
           {"level 0", {cv::IMWRITE_PNG_COMPRESSION, 0}}}) {
    std::vector<uchar> png;
    const int64_t t0 = util::MonotonicNs();
    for (int i = 0; i < 10; ++i) cv::imencode(".png", frames[i % frames.size()], png, params);
    const int64_t t1 = util::MonotonicNs();
    for (int i = 0; i < 10; ++i) cv::imdecode(png, cv::IMREAD_UNCHANGED);
    const int64_t t2 = util::MonotonicNs();
    std::printf("PNG %-16s %7zu bytes, encode %.1f ms, decode %.1f ms\n", name, png.size(), (t1 - t0) * 1e-7, (t2 - t1) * 1e-7);
  }
  double none = 0, preview = 0, grabbed = 0;
  for (int i = 0; i < pairs; ++i) {
    none += run(kNone);
    preview += run(kPreview);
    grabbed += run(kGrabs);
  }
  std::printf("mean fps: none %.2f, preview %.2f, grabs %.2f; ratio preview/none %.3f, grabs/none %.3f\n", none / pairs,
              preview / pairs, grabbed / pairs, preview / none, grabbed / none);
  return 0;
}
