// birdseye-belief: sends a robot's belief (its own trajectory and, optionally, the objects it
// believed it saw) from files to the aggregator, so it is logged beside the ground truth. The
// same channel a robot uses live through BeliefSender (aggregator/belief_client.h).
#include <chrono>
#include <cstdio>
#include <thread>

#include <CLI/CLI.hpp>

#include "aggregator/belief_client.h"
#include "core/messages/belief_files.h"
#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "core/util/tool_main.h"

namespace {

int Run(const birdseye::aggregator::BeliefSendOptions& o) {
  using namespace birdseye;
  const auto poses = o.trajectory.empty() ? std::vector<geometry::Pose2>{} : geometry::LoadTrajectory(o.trajectory);
  const auto objects = o.observations.empty() ? std::vector<messages::TimedObservation>{} : messages::LoadObservations(o.observations);
  auto beliefs = messages::BeliefsFromFiles(o.robot, poses, objects);
  if (beliefs.empty()) throw util::ConfigError(o.trajectory.empty() ? o.observations : o.trajectory, "", "no beliefs in the file");
  aggregator::BeliefSender sender(o.endpoint, o.queue_limit, o.keys.Load());
  const auto start = std::chrono::system_clock::now();
  const int64_t now_ns = util::WallNs();
  const int64_t t0 = beliefs.front().t_ns;
  for (size_t i = 0; i < beliefs.size(); ++i) {
    auto& b = beliefs[i];
    if (o.restamp) {
      const double file_s = (b.t_ns - t0) * 1e-9 / o.speed;
      std::this_thread::sleep_until(start + std::chrono::nanoseconds(static_cast<int64_t>(file_s * 1e9)));
      b.t_ns = now_ns + static_cast<int64_t>(file_s * 1e9);
    }
    sender.Send(b, /*block=*/true);
    if (i % 100 == 0 || i + 1 == beliefs.size()) std::fprintf(stderr, "\rsent %zu/%zu beliefs", i + 1, beliefs.size());
  }
  std::fprintf(stderr, "\n");
  sender.Flush(5000);
  std::printf("%s: sent %llu beliefs of %s to %s\n", "birdseye-belief", static_cast<unsigned long long>(sender.sent()),
              o.robot.c_str(), o.endpoint.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace birdseye;
  aggregator::BeliefSendOptions o;
  std::string log_level = "info";
  CLI::App app{"birdseye-belief: a robot's belief from files to the aggregator"};
  app.add_option("--aggregator", o.endpoint, "aggregator ingest endpoint")->capture_default_str();
  app.add_option("--robot", o.robot, "the believing robot's name")->required();
  app.add_option("--trajectory", o.trajectory, "belief poses, TUM (t x y z qx qy qz qw) or CSV (t,x,y,yaw)");
  app.add_option("--objects", o.observations, "believed objects, CSV t,label,x,y (polygon frame)");
  app.add_flag("--restamp", o.restamp,
               "replay now: times shifted so the first belief is now, sent in real time (default: file times are "
               "aggregator-clock seconds, sent at once)");
  app.add_option("--speed", o.speed, "with --restamp: replay speed factor")->capture_default_str();
  app.add_option("--queue-limit", o.queue_limit, "beliefs queued before sending blocks")->capture_default_str();
  net::AddClientKeyFlags(&app, &o.keys);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  return util::RunTool(app, argc, argv, "birdseye-belief", log_level, [&] {
    std::string why;
    if (!o.Check(&why)) throw std::invalid_argument(why);
    BE_LOG_INFO("birdseye-belief: aggregator={} robot={} trajectory={} objects={} restamp={} speed={} queue-limit={}", o.endpoint,
                o.robot, o.trajectory.empty() ? "(none)" : o.trajectory, o.observations.empty() ? "(none)" : o.observations,
                o.restamp, o.speed, o.queue_limit);
    return Run(o);
  });
}
