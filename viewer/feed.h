#pragma once
// Where the viewer's model gets what it shows, behind one interface so that live, one-node,
// replay and synthetic input all draw through the same loop: the app calls Advance once per
// frame and draws the model. Feeds know no window; tests drive them directly.
#include <memory>
#include <string>

#include <zmq.hpp>

#include "viewer/model.h"
#include "viewer/options.h"

namespace birdseye::viewer {

class ReplayFeed;

// One source of world states, events, statuses and beliefs. Not thread-safe: the UI thread
// owns it. Advance never throws; malformed input is counted and logged at a limited rate.
class Feed {
 public:
  virtual ~Feed() = default;
  // Moves the feed on by dt_s (wall time since the previous call, s) and puts into the model
  // what arrived or became due.
  virtual void Advance(double dt_s, Model* model) = 0;
  // The source as the panels name it, e.g. "tcp://127.0.0.1:5556".
  virtual std::string Describe() const = 0;
  // True when an aggregator records what is shown (live from its PUB socket).
  virtual bool recorded() const { return false; }
  // The replay's controls (the timeline) when this feed replays a recording; nullptr otherwise.
  virtual ReplayFeed* replay() { return nullptr; }
};

// The model the feed draws into: the field and zone files of the options loaded (a synthetic
// feed's made-up site instead of the field's robots and zones). Throws util::ConfigError naming
// the file and field.
std::unique_ptr<Model> MakeModel(const ViewerOptions& options);

// The feed the options ask for: --synthetic, --replay, --node, else the aggregator's
// --subscribe. Sockets are made in *context, which must outlive the feed. Throws
// util::ConfigError for an unreadable recording or an endpoint that cannot be connected.
std::unique_ptr<Feed> MakeFeed(const ViewerOptions& options, zmq::context_t* context);

}  // namespace birdseye::viewer
