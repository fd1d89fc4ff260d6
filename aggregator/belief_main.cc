// birdseye-belief: sends a robot's belief (its own trajectory and, optionally, the objects it
// believed it saw) from files to the aggregator, so it is logged beside the ground truth. The
// same channel a robot uses live through BeliefSender (aggregator/belief_client.h).
#include <chrono>
#include <cstdio>
#include <thread>

#include <CLI/CLI.hpp>

#include "aggregator/belief_client.h"
#include "core/util/config_error.h"
#include "core/messages/belief_files.h"

int main(int argc, char** argv) {
  using namespace birdseye;
  std::string endpoint = "tcp://127.0.0.1:5555", robot, trajectory, observations;
  bool restamp = false;
  double speed = 1.0;
  CLI::App app{"birdseye-belief: a robot's belief from files to the aggregator"};
  app.add_option("--aggregator", endpoint, "aggregator ingest endpoint")->capture_default_str();
  app.add_option("--robot", robot, "the believing robot's name")->required();
  app.add_option("--trajectory", trajectory, "belief poses, TUM (t x y z qx qy qz qw) or CSV (t,x,y,yaw)");
  app.add_option("--objects", observations, "believed objects, CSV t,label,x,y (polygon frame)");
  app.add_flag("--restamp", restamp,
               "replay now: times shifted so the first belief is now, sent in real time (default: file times are "
               "aggregator-clock seconds, sent at once)");
  app.add_option("--speed", speed, "with --restamp: replay speed factor")->capture_default_str()->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    if (trajectory.empty() && observations.empty()) {
      throw util::ConfigError("birdseye-belief", "", "give --trajectory, --objects or both");
    }
    const auto poses = trajectory.empty() ? std::vector<geometry::Pose2>{} : geometry::LoadTrajectory(trajectory);
    const auto objects = observations.empty() ? std::vector<messages::TimedObservation>{} : messages::LoadObservations(observations);
    auto beliefs = messages::BeliefsFromFiles(robot, poses, objects);
    if (beliefs.empty()) throw util::ConfigError(trajectory.empty() ? observations : trajectory, "", "no beliefs in the file");
    aggregator::BeliefSender sender(endpoint);
    const auto start = std::chrono::system_clock::now();
    const int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(start.time_since_epoch()).count();
    const int64_t t0 = beliefs.front().t_ns;
    for (size_t i = 0; i < beliefs.size(); ++i) {
      auto& b = beliefs[i];
      if (restamp) {
        const double file_s = (b.t_ns - t0) * 1e-9 / speed;
        std::this_thread::sleep_until(start + std::chrono::nanoseconds(static_cast<int64_t>(file_s * 1e9)));
        b.t_ns = now_ns + static_cast<int64_t>(file_s * 1e9);
      }
      sender.Send(b, /*block=*/true);
      if (i % 100 == 0 || i + 1 == beliefs.size()) std::fprintf(stderr, "\rsent %zu/%zu beliefs", i + 1, beliefs.size());
    }
    std::fprintf(stderr, "\n");
    sender.Flush(5000);
    std::printf("%s: sent %llu beliefs of %s to %s\n", "birdseye-belief", static_cast<unsigned long long>(sender.sent()),
                robot.c_str(), endpoint.c_str());
  } catch (const util::ConfigError& e) {
    std::fprintf(stderr, "birdseye-belief: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
