#include "core/messages/messages.h"

#include <set>
#include <sstream>

#include <gtest/gtest.h>

namespace birdseye::messages {
namespace {

TEST(EventKind, EveryKindRoundTripsThroughItsName) {
  std::set<std::string> names;
  for (const EventKind k : kAllEventKinds) {
    const std::string name = ToString(k);
    EXPECT_TRUE(names.insert(name).second) << name << " twice";
    EXPECT_NE(name, "unknown");
    EXPECT_EQ(EventKindFromString(name), k) << name;
  }
  EXPECT_EQ(ToString(EventKind::kZoneStale), "zone_stale");
  EXPECT_EQ(ToString(EventKind::kContactEnd), "contact_end");
  EXPECT_EQ(EventKindFromString("region_leave"), EventKind::kRegionLeave);
}

TEST(EventKind, OtherStringsAreNotKinds) {
  for (const char* bad : {"", "unknown", "Zone_Stale", "zone-stale", "contact ", " contact", "contactend"}) {
    EXPECT_FALSE(EventKindFromString(bad)) << "'" << bad << "'";
  }
}

TEST(EventKind, PrintsAsItsName) {
  std::ostringstream os;
  os << EventKind::kLineCross << " " << TrackState::kCoasting;
  EXPECT_EQ(os.str(), "line_cross coasting");
}

TEST(TrackState, Names) {
  EXPECT_EQ(ToString(TrackState::kTentative), "tentative");
  EXPECT_EQ(ToString(TrackState::kConfirmed), "confirmed");
  EXPECT_EQ(ToString(TrackState::kCoasting), "coasting");
  EXPECT_EQ(ToString(TrackState::kLost), "lost");
}

// Defaulted equality sees every field: one changed field makes two messages differ.
TEST(Messages, EqualityComparesEveryField) {
  Detection a;
  Detection b = a;
  EXPECT_EQ(a, b);
  b.corners_px[3].y() = 1;
  EXPECT_NE(a, b);
  b = a;
  b.cov_xy(1, 0) = 1e-9;
  EXPECT_NE(a, b);
  Belief p, q;
  q.objects = {{"ball", 0, 0}};
  EXPECT_NE(p, q);
  p.objects = {{"ball", 0, 0}};
  EXPECT_EQ(p, q);
}

}  // namespace
}  // namespace birdseye::messages
