#pragma once
// Replay of an aggregator recording: the model as it was at the replay position, moved on by
// wall time times the speed, and the controls the timeline drives (play/pause, speed, step,
// seek).
#include <string>
#include <vector>

#include "core/messages/messages.h"
#include "viewer/feed.h"

namespace birdseye::viewer {

// What the viewer replays from a recording.
struct Recording {
  std::vector<messages::WorldState> states;  // time order
  std::vector<messages::Event> events;       // recording order
  std::vector<messages::Belief> beliefs;     // time order (Belief::Time)
  // From the first to the last world state, s.
  double length_s() const { return states.empty() ? 0 : (states.back().t_ns - states.front().t_ns) * 1e-9; }
};

// Reads birdseye/world, event and belief from an MCAP file or a folder of segments; malformed
// messages are skipped. Throws util::ConfigError naming the path when it holds no world state.
Recording LoadRecording(const std::string& path);

// The model as it is at recording time t_ns: Reset, then the states, events and beliefs of the
// trail window (t_ns - trail_s, t_ns] fed in time order (states from exactly trail_s before), so
// the same t_ns always gives the same picture.
void SeekTo(const Recording& recording, int64_t t_ns, double trail_s, Model* model);

struct ReplayOptions {
  double start_s = 0;    // first position, s from the recording's first world state (0..length)
  double speed = 1.0;    // recording s per wall s (> 0)
  bool playing = true;   // false: start paused
  bool hold = false;     // true: wall time does not move the position, only the controls (screenshots)
  double trail_s = 10;   // trail window fed at each position, s (>= 0)
  // False with *why naming the option (--time, --speed, --trail) and its range for a recording
  // of length_s seconds.
  bool Check(double length_s, std::string* why) const;
};

// Not thread-safe (see Feed).
class ReplayFeed : public Feed {
 public:
  // Throws util::ConfigError naming the recording and the option when options fail Check.
  ReplayFeed(Recording recording, std::string source, const ReplayOptions& options);
  // When playing (and not holding) moves the position on by dt_s * speed, stopping at the end;
  // after any move (or the first call) puts the model at the position with SeekTo.
  void Advance(double dt_s, Model* model) override;
  std::string Describe() const override { return source_; }
  ReplayFeed* replay() override { return this; }

  // The timeline: position and length, s from the recording's first world state.
  double position_s() const { return position_s_; }
  double length_s() const { return recording_.length_s(); }
  bool playing() const { return playing_; }
  void set_playing(bool playing) { playing_ = playing; }
  double speed() const { return speed_; }
  void set_speed(double speed) { speed_ = speed; }
  // Pauses and moves one 30 Hz frame (1/30 s) on; the model follows at the next Advance.
  void Step();
  // Moves to position_s (clamped to 0..length); the model follows at the next Advance.
  void Seek(double position_s);

 private:
  Recording recording_;
  std::string source_;
  double trail_s_;
  bool hold_;
  double position_s_;
  double speed_;
  bool playing_;
  bool stale_ = true;  // the model is not yet at position_s_
};

}  // namespace birdseye::viewer
