#pragma once
// What the aggregator accepts from the network at the message level (issue 12, "Limits at run
// time"): bounded names, texts and repeated fields, finite detections, capture times near their
// receipt, clock offsets bounded and without sudden jumps. Pure functions and one small state
// machine, free of sockets and clocks: the ingest router (aggregator/ingest_router.h) calls them
// and counts each refusal through IngestRouter::Refuse under the reason these return.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/messages/messages.h"

namespace birdseye::aggregator {

struct IngestLimits {
  int max_name_length = 64;      // --max-name-length: node ids and robot names, characters of [A-Za-z0-9_.-]
  int max_text_length = 4096;    // --max-text-length: any other text field (versions, errors, labels), bytes
  int max_detections = 256;      // --max-detections: robot detections per zone frame
  int max_known_tags = 1024;     // --max-known-tags: floor and landmark tag ids per zone frame
  int max_objects = 256;         // --max-objects: objects per robot belief
  int max_zones = 64;            // --max-zones: node ids known at once (frames or statuses); more are refused
  double capture_window_s = 2;   // --capture-window: a frame's capture time (aggregator clock) within receipt +- this, s
  double max_clock_offset_s = 5;   // --max-clock-offset: a node's reported clock offset within +- this, s
  double max_clock_jump_s = 0.1;   // --max-clock-jump: an offset this far from the accepted one is a jump, s
  double clock_jump_settle_s = 10; // --clock-jump-settle: a jump is taken once every status agreed on it this long, s
  // True when in range; otherwise false with *why naming the flag (--max-name-length, ...) and
  // its range.
  bool Check(std::string* why = nullptr) const;
};

// Why a message is refused: the reason (a snake_case word, see IngestRouter::Refuse) and a
// detail for the log line (bounded: never echoes more than a few dozen characters of input).
struct Refusal {
  std::string reason;
  std::string detail;
};

// True when name is 1..max_length characters, each of [A-Za-z0-9_.-].
bool IsGoodName(std::string_view name, int max_length);
// At most max_chars of s for a log line, other than printable ASCII as '?', "..." when cut.
std::string Printable(std::string_view s, size_t max_chars = 40);

// The first limit a zone frame breaks, checked in this order: "bad_name" (node_id, a detection's
// robot label unless empty), "too_many_detections", "too_many_tags" (known_tags), "bad_value"
// (a detection's x, y, yaw, yaw_var or cov_xy not finite, |x| or |y| over 1e6 m, yaw_var < 0, or
// cov_xy not symmetric with non-negative diagonal), "capture_time" (a detection's own
// t_capture_ns, when set, before the frame's or more than kMaxDetectionDelayNs after it: a
// readout of at most 1 s and half an exposure of at most 1 s); nullopt when it passes.
inline constexpr int64_t kMaxDetectionDelayNs = 1'500'000'000;
std::optional<Refusal> CheckFrame(const messages::ZoneFrame& frame, const IngestLimits& limits);
// For a node status: "bad_name" (node_id), "too_long" (any other text field).
std::optional<Refusal> CheckStatus(const messages::NodeStatus& status, const IngestLimits& limits);
// For a belief: "bad_name" (robot), "too_many_objects", "too_long" (an object's label).
std::optional<Refusal> CheckBelief(const messages::Belief& belief, const IngestLimits& limits);
// "capture_time" when capture_ns (a frame's capture time on the aggregator clock, its node's
// offset applied) is outside receipt_ns +- capture_window_s; nullopt otherwise.
std::optional<Refusal> CheckCaptureTime(int64_t capture_ns, int64_t receipt_ns, const IngestLimits& limits);

// One node's clock offset (aggregator minus node, as its statuses report it), guarded: an offset
// beyond +- max_clock_offset_s is refused; once one is accepted, a report more than
// max_clock_jump_s from it is refused as a jump, and taken only when every status for
// clock_jump_settle_s has reported (within max_clock_jump_s of each other) the new value: a node
// whose clock really stepped is followed after the settle time, while a forger alternating with
// the real node's statuses never is. Value type; not thread-safe.
class ClockOffsetGuard {
 public:
  // A reported offset at receipt_ns (aggregator clock): nullopt when accepted (offset() is it
  // now), else the "clock_offset" refusal (offset() unchanged).
  std::optional<Refusal> Report(int64_t offset_ns, int64_t receipt_ns, const IngestLimits& limits);
  // The accepted offset, ns (0 before any).
  int64_t offset() const { return offset_ns_; }
  bool accepted() const { return accepted_; }

 private:
  bool accepted_ = false;
  int64_t offset_ns_ = 0;
  bool candidate_ = false;  // a jump being watched
  int64_t candidate_ns_ = 0, candidate_since_ns_ = 0;
};

}  // namespace birdseye::aggregator
