#include "viewer/feed.h"

#include "core/field/field_layout.h"
#include "core/vision/zone.h"
#include "viewer/aggregator_feed.h"
#include "viewer/node_feed.h"
#include "viewer/replay_feed.h"
#include "viewer/synthetic_feed.h"

namespace birdseye::viewer {

std::unique_ptr<Model> MakeModel(const ViewerOptions& o) {
  field::FieldLayout layout = field::LoadFieldLayout(o.field_path);
  std::vector<vision::Zone> zones;
  for (const auto& path : o.zone_paths) zones.push_back(vision::LoadZone(path));
  if (o.synthetic_robots > 0) MakeSyntheticSite(o.synthetic_robots, o.synthetic_zones, &layout, &zones);
  auto model = std::make_unique<Model>(std::move(layout), o.trail_seconds);
  for (const auto& z : zones) model->AddZone(z);
  return model;
}

std::unique_ptr<Feed> MakeFeed(const ViewerOptions& o, zmq::context_t* context) {
  // A screenshot of the made-up site is the same at every run: frame n at n / 30 s.
  if (o.synthetic_robots > 0) return std::make_unique<SyntheticFeed>(o.synthetic_zones, o.screenshot.empty() ? 0.0 : 1.0 / 30);
  if (!o.replay.empty()) {
    ReplayOptions r;
    r.start_s = o.replay_start_s;
    r.speed = o.speed;
    r.playing = !o.paused;
    // A screenshot shows the position asked for, however long the frames before it took.
    r.hold = !o.screenshot.empty();
    r.trail_s = o.trail_seconds;
    return std::make_unique<ReplayFeed>(LoadRecording(o.replay), o.replay, r);
  }
  if (!o.node.empty()) return std::make_unique<NodeFeed>(context, o.node);
  return std::make_unique<AggregatorFeed>(context, o.subscribe, o.keys.Load());
}

}  // namespace birdseye::viewer
