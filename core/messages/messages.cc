#include "core/messages/messages.h"

#include <ostream>

namespace birdseye::messages {

static_assert(static_cast<size_t>(EventKind::kConfigApplied) + 1 == kAllEventKinds.size(), "kAllEventKinds must list every EventKind");

std::string ToString(CameraState s) {
  switch (s) {
    case CameraState::kUnknown: return "unknown";
    case CameraState::kOk: return "ok";
    case CameraState::kNoFrames: return "no_frames";
    case CameraState::kEnded: return "ended";
    case CameraState::kReopening: return "reopening";
  }
  return "unknown";
}

std::string ToString(TrackState s) {
  switch (s) {
    case TrackState::kTentative: return "tentative";
    case TrackState::kConfirmed: return "confirmed";
    case TrackState::kCoasting: return "coasting";
    case TrackState::kLost: return "lost";
  }
  return "unknown";
}

std::string ToString(EventKind k) {
  switch (k) {
    case EventKind::kZoneStale: return "zone_stale";
    case EventKind::kZoneBack: return "zone_back";
    case EventKind::kTrackNew: return "track_new";
    case EventKind::kTrackLost: return "track_lost";
    case EventKind::kHandover: return "handover";
    case EventKind::kDropped: return "dropped";
    case EventKind::kRegionEnter: return "region_enter";
    case EventKind::kRegionLeave: return "region_leave";
    case EventKind::kLineCross: return "line_cross";
    case EventKind::kContact: return "contact";
    case EventKind::kContactEnd: return "contact_end";
    case EventKind::kCameraMoved: return "camera_moved";
    case EventKind::kCameraSettled: return "camera_settled";
    case EventKind::kCameraReregistered: return "camera_reregistered";
    case EventKind::kConfigRefused: return "config_refused";
    case EventKind::kConfigApplied: return "config_applied";
    case EventKind::kOther: return "other";
  }
  return "unknown";
}

std::string KindName(const Event& e) { return e.kind == EventKind::kOther ? e.kind_name : ToString(e.kind); }

std::optional<EventKind> EventKindFromString(std::string_view name) {
  for (const EventKind k : kAllEventKinds) {
    if (ToString(k) == name) return k;
  }
  return std::nullopt;
}

std::ostream& operator<<(std::ostream& os, TrackState s) { return os << ToString(s); }

std::ostream& operator<<(std::ostream& os, EventKind k) { return os << ToString(k); }

}  // namespace birdseye::messages
