// Detection rate of the node loop (ZonePipeline::Feed + CameraServer::Offer) with nobody using
// the camera service, against the same loop while a client grabs PNG frames back to back and a
// preview subscriber streams (2 fps). Phases alternate (none, clients, none, ...) so machine
// drift falls on both; prints each phase's fps and the ratio clients / none (aim: >= 0.95).
// Usage: node_camera_server_benchmark [SECONDS_PER_PHASE=4] [PHASE_PAIRS=3] [THREADS=1]
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <thread>
#include <vector>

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
  auto run = [&](bool clients) {
    std::atomic<bool> stop{false};
    std::atomic<uint64_t> grabs{0}, previews{0};
    std::vector<std::thread> helpers;
    if (clients) {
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
    std::printf("%-8s %7.2f fps%s\n", clients ? "clients" : "none", fps,
                clients ? (" (" + std::to_string(grabs.load()) + " PNG grabs, " + std::to_string(previews.load()) + " previews)").c_str()
                        : "");
    std::fflush(stdout);
    return fps;
  };
  std::printf("1280x720, %d robots, detector threads %d, %.1f s phases, %d pairs\n", so.robots, threads, seconds, pairs);
  double none = 0, with = 0;
  for (int i = 0; i < pairs; ++i) {
    none += run(false);
    with += run(true);
  }
  std::printf("mean fps: none %.2f, clients %.2f, ratio clients/none %.3f\n", none / pairs, with / pairs, with / none);
  return 0;
}
