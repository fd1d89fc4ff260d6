#include "core/messages/messages.h"

namespace birdseye::messages {

std::string ToString(TrackState s) {
  switch (s) {
    case TrackState::kTentative: return "tentative";
    case TrackState::kConfirmed: return "confirmed";
    case TrackState::kCoasting: return "coasting";
    case TrackState::kLost: return "lost";
  }
  return "unknown";
}

}  // namespace birdseye::messages
