#include "viewer/options.h"

#include <gtest/gtest.h>

namespace birdseye::viewer {
namespace {

ViewerOptions Valid() {
  ViewerOptions o;
  o.field_path = "field.yaml";
  return o;
}

// Check must fail and name the option as the user types it.
void ExpectRejected(const ViewerOptions& o, const std::string& option) {
  std::string why;
  EXPECT_FALSE(o.Check(&why)) << option;
  EXPECT_NE(why.find(option), std::string::npos) << why;
}

TEST(ViewerOptions, DefaultsWithAFieldPass) {
  std::string why;
  EXPECT_TRUE(Valid().Check(&why)) << why;
}

TEST(ViewerOptions, EachOutOfRangeOptionIsNamedWithItsRange) {
  struct Case {
    std::string option;
    void (*spoil)(ViewerOptions*);
  };
  const Case cases[] = {
      {"--field", [](ViewerOptions* o) { o->field_path.clear(); }},
      {"--width", [](ViewerOptions* o) { o->width = 199; }},
      {"--height", [](ViewerOptions* o) { o->height = 149; }},
      {"--speed", [](ViewerOptions* o) { o->speed = 0; }},
      {"--time", [](ViewerOptions* o) { o->replay_start_s = -1; }},
      {"--trail", [](ViewerOptions* o) { o->trail_seconds = -0.5; }},
      {"--frames", [](ViewerOptions* o) { o->frames = 0; }},
      {"--synthetic", [](ViewerOptions* o) { o->synthetic_robots = -1; }},
      {"--synthetic-zones", [](ViewerOptions* o) { o->synthetic_zones = 0; }},
      {"--bench", [](ViewerOptions* o) { o->bench_seconds = -1; }},
  };
  for (const auto& c : cases) {
    ViewerOptions o = Valid();
    c.spoil(&o);
    ExpectRejected(o, c.option);
  }
  // The range itself is in the message.
  ViewerOptions o = Valid();
  o.width = 100;
  std::string why;
  o.Check(&why);
  EXPECT_NE(why.find("200..16384"), std::string::npos) << why;
  EXPECT_NE(why.find("got 100"), std::string::npos) << why;
}

TEST(ViewerOptions, FeedsAreAlternatives) {
  ViewerOptions o = Valid();
  o.replay = "log";
  o.synthetic_robots = 3;
  ExpectRejected(o, "--replay, --node, --synthetic");
  o.synthetic_robots = 0;
  o.node = "tcp://127.0.0.1:5560";
  ExpectRejected(o, "--replay, --node, --synthetic");
  o.replay.clear();
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
}

TEST(ViewerOptions, EchoNamesTheFeedAndTheWindow) {
  ViewerOptions o = Valid();
  o.replay = "log";
  o.replay_start_s = 1.5;
  o.highlight = {"r1", "r2"};
  const std::string s = ToString(o);
  EXPECT_NE(s.find("field=field.yaml"), std::string::npos) << s;
  EXPECT_NE(s.find("feed=replay replay=log time=1.5s"), std::string::npos) << s;
  EXPECT_NE(s.find("window=1280x720"), std::string::npos) << s;
  EXPECT_NE(s.find("highlight=r1,r2"), std::string::npos) << s;
  EXPECT_EQ(s.find('\n'), std::string::npos) << "one line";
  o = Valid();
  EXPECT_NE(ToString(o).find("feed=aggregator subscribe=tcp://127.0.0.1:5556"), std::string::npos) << ToString(o);
}

}  // namespace
}  // namespace birdseye::viewer
