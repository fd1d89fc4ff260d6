#include "aggregator/metrics.h"

#include <cmath>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

#include "aggregator/metrics_testing.h"

namespace birdseye::aggregator {
namespace {

constexpr int64_t kSecond = 1'000'000'000;

// Two nodes (zone1 with a status, zone2 stale and without one), two tracked robots (one named
// to need escaping), a third layout robot without a track, counters all different.
MetricsState KnownState() {
  MetricsState s;
  s.version = "1.2.3-4-gabc";
  s.start_ns = 1000 * kSecond;
  s.now_ns = 1100 * kSecond;
  s.ingest.messages = 2000;
  s.ingest.malformed = 7;
  s.ingest.unknown_topics = 2;
  s.ingest.bad_parts = 1;
  s.ingest.frames = 1500;
  s.ingest.statuses = 40;
  s.ingest.beliefs = 3;
  s.ingest.pings = 90;
  s.ingest.world_published = 3000;
  s.ingest.published = 4500;
  s.ingest.core.detections = 2900;
  s.ingest.core.applied = 2800;
  s.ingest.core.down_weighted = 11;
  s.ingest.core.rejected = 12;
  s.ingest.core.too_late = 13;
  s.ingest.core.unknown_robot = 14;
  s.ingest.core.handovers = 5;
  s.ingest.core.field_events = 6;
  messages::ZoneHealth z1;
  z1.node_id = "zone1";
  z1.fps = 29.5;
  z1.last_frame_ns = 1099 * kSecond + 500'000'000;
  z1.clock_offset_ns = -2'500'000;
  z1.calibration_id = "cal-7";
  z1.frames = 1200;
  z1.capture_to_aggregator_ms = 12.5;
  z1.transport_ms = 0.75;
  messages::ZoneHealth z2;
  z2.node_id = "zone2";
  z2.stale = true;
  z2.last_frame_ns = 1090 * kSecond;
  z2.frames = 300;
  s.world.zones = {z1, z2};
  messages::NodeStatus st;
  st.node_id = "zone1";
  st.fps = 30;
  st.capture_to_result_ms = 20;
  st.detect_ms = 4;
  st.map_ms = 0.5;
  st.frames = 1250;
  st.dropped_frames = 17;
  st.dropped_messages = 2;
  st.cpu_temperature_c = std::numeric_limits<double>::quiet_NaN();
  st.load_1m = 1.25;
  st.camera_state = messages::CameraState::kOk;
  st.calibration_id = "cal-7";
  st.calibration_residual_px = 0.375;
  st.clock_rtt_ms = 1.5;
  s.node_statuses["zone1"] = {st, 1098 * kSecond};
  messages::Track r1;
  r1.robot = "r1";
  r1.state = messages::TrackState::kConfirmed;
  r1.last_seen_ns = 1099 * kSecond + 750'000'000;
  r1.zones = {"zone1", "zone2"};
  messages::Track odd;
  odd.robot = "odd \"r\"\\\n";
  odd.state = messages::TrackState::kCoasting;
  odd.last_seen_ns = 1098 * kSecond;
  odd.zones = {"zone1"};
  s.world.tracks = {odd, r1};
  s.robots = {"r1", "r3"};
  s.recording = {true, 123456789, 3, 5555, 4, 321, 12.5, true, 65536};
  return s;
}

ParsedExposition ParseOrFail(const std::string& text) {
  std::string why;
  const auto parsed = ParseExposition(text, &why);
  EXPECT_TRUE(parsed) << why << "\n" << text;
  return parsed.value_or(ParsedExposition{});
}

TEST(Metrics, EveryLineFollowsTheExpositionFormatAndEveryFamilyHasHelpAndType) {
  const std::string text = RenderMetrics(KnownState());
  const ParsedExposition p = ParseOrFail(text);
  ASSERT_GT(p.samples.size(), 50u);
  for (const auto& s : p.samples) {
    const std::string family = p.FamilyOf(s.name);
    EXPECT_TRUE(p.types.count(family)) << s.name << " has no TYPE";
    EXPECT_TRUE(p.helps.count(family)) << s.name << " has no HELP";
    EXPECT_EQ(s.name.rfind("birdseye_", 0), 0u) << s.name;
    EXPECT_FALSE(s.timestamp_ms) << s.name;
    if (p.types.at(family) == "counter") {
      EXPECT_TRUE(s.name.ends_with("_total")) << s.name;
      EXPECT_GE(s.value, 0) << s.name;
    }
  }
  for (const auto& [family, type] : p.types) EXPECT_FALSE(p.Samples(family).empty()) << family << " has no samples";
}

TEST(Metrics, NodeValuesAreTheStatesInBaseUnits) {
  const ParsedExposition p = ParseOrFail(RenderMetrics(KnownState()));
  auto node = [&](const std::string& name, const std::string& id) {
    const auto v = p.Value(name, {{"node", id}});
    EXPECT_TRUE(v) << name << "{node=" << id << "}";
    return v.value_or(-12345);
  };
  EXPECT_EQ(node("birdseye_node_up", "zone1"), 1);
  EXPECT_EQ(node("birdseye_node_up", "zone2"), 0);
  EXPECT_EQ(node("birdseye_node_frames_per_second", "zone1"), 29.5);
  EXPECT_EQ(node("birdseye_node_frames_received_total", "zone1"), 1200);
  EXPECT_EQ(node("birdseye_node_frames_received_total", "zone2"), 300);
  EXPECT_EQ(node("birdseye_node_last_frame_age_seconds", "zone1"), 0.5);
  EXPECT_EQ(node("birdseye_node_last_frame_age_seconds", "zone2"), 10);
  EXPECT_EQ(node("birdseye_node_last_status_age_seconds", "zone1"), 2);
  EXPECT_EQ(node("birdseye_node_capture_to_aggregator_seconds", "zone1"), 0.0125);
  EXPECT_EQ(node("birdseye_node_transport_seconds", "zone1"), 0.00075);
  EXPECT_EQ(node("birdseye_node_clock_offset_seconds", "zone1"), -0.0025);
  EXPECT_EQ(node("birdseye_node_camera_frames_per_second", "zone1"), 30);
  EXPECT_EQ(node("birdseye_node_detect_seconds", "zone1"), 0.004);
  EXPECT_EQ(node("birdseye_node_map_seconds", "zone1"), 0.0005);
  EXPECT_EQ(node("birdseye_node_capture_to_result_seconds", "zone1"), 0.02);
  EXPECT_EQ(node("birdseye_node_frames_processed_total", "zone1"), 1250);
  EXPECT_EQ(node("birdseye_node_dropped_frames_total", "zone1"), 17);
  EXPECT_EQ(node("birdseye_node_dropped_messages_total", "zone1"), 2);
  EXPECT_TRUE(std::isnan(node("birdseye_node_cpu_temperature_celsius", "zone1"))) << "unknown on the node";
  EXPECT_EQ(node("birdseye_node_load1", "zone1"), 1.25);
  EXPECT_EQ(node("birdseye_node_clock_rtt_seconds", "zone1"), 0.0015);
  EXPECT_EQ(node("birdseye_node_calibration_residual_pixels", "zone1"), 0.375);
  EXPECT_EQ(p.Value("birdseye_node_calibration_info", {{"node", "zone1"}, {"calibration", "cal-7"}}), 1);
  EXPECT_EQ(p.Value("birdseye_node_camera_state", {{"node", "zone1"}, {"state", "ok"}}), 1);
  EXPECT_EQ(p.Value("birdseye_node_camera_state", {{"node", "zone1"}, {"state", "no_frames"}}), 0);
  // zone2 sent no status: what only a status tells is unknown, its counters zero.
  for (const char* name : {"birdseye_node_detect_seconds", "birdseye_node_cpu_temperature_celsius", "birdseye_node_load1",
                           "birdseye_node_last_status_age_seconds", "birdseye_node_calibration_residual_pixels"}) {
    EXPECT_TRUE(std::isnan(node(name, "zone2"))) << name;
  }
  EXPECT_EQ(node("birdseye_node_dropped_frames_total", "zone2"), 0);
  EXPECT_EQ(p.Value("birdseye_node_camera_state", {{"node", "zone2"}, {"state", "unknown"}}), 1);
  EXPECT_EQ(p.Samples("birdseye_node_detect_seconds").size(), 2u) << "one series per node";
}

TEST(Metrics, RobotStatesAreOneHotWithAgesAndEscapedNames) {
  const ParsedExposition p = ParseOrFail(RenderMetrics(KnownState()));
  const std::string odd = "odd \"r\"\\\n";
  for (const char* state : {"tentative", "confirmed", "coasting", "lost"}) {
    EXPECT_EQ(p.Value("birdseye_robot_state", {{"robot", "r1"}, {"state", state}}), std::string(state) == "confirmed") << state;
    EXPECT_EQ(p.Value("birdseye_robot_state", {{"robot", odd}, {"state", state}}), std::string(state) == "coasting") << state;
    EXPECT_EQ(p.Value("birdseye_robot_state", {{"robot", "r3"}, {"state", state}}), 0) << "r3 has no track";
  }
  EXPECT_EQ(*p.Value("birdseye_robot_last_seen_age_seconds", {{"robot", "r1"}}), 0.25);
  EXPECT_EQ(*p.Value("birdseye_robot_last_seen_age_seconds", {{"robot", odd}}), 2);
  EXPECT_TRUE(std::isnan(*p.Value("birdseye_robot_last_seen_age_seconds", {{"robot", "r3"}})));
  EXPECT_EQ(p.Value("birdseye_robot_zones", {{"robot", "r1"}}), 2);
  EXPECT_EQ(p.Samples("birdseye_robot_last_seen_age_seconds").size(), 3u);
  const std::string text = RenderMetrics(KnownState());
  EXPECT_NE(text.find("birdseye_robot_zones{robot=\"odd \\\"r\\\"\\\\\\n\"} 1\n"), std::string::npos) << text;
}

TEST(Metrics, AggregatorCountersRecordingAndBuildInfo) {
  const ParsedExposition p = ParseOrFail(RenderMetrics(KnownState()));
  EXPECT_EQ(p.Value("birdseye_build_info", {{"version", "1.2.3-4-gabc"}}), 1);
  EXPECT_EQ(p.Value("birdseye_start_time_seconds"), 1000);
  EXPECT_EQ(p.Value("birdseye_uptime_seconds"), 100);
  EXPECT_EQ(p.Value("birdseye_messages_received_total", {{"topic", "birdseye/frame"}}), 1500);
  EXPECT_EQ(p.Value("birdseye_messages_received_total", {{"topic", "birdseye/status"}}), 40);
  EXPECT_EQ(p.Value("birdseye_messages_received_total", {{"topic", "birdseye/belief"}}), 3);
  EXPECT_EQ(p.Value("birdseye_messages_received_total", {{"topic", "clock"}}), 90);
  EXPECT_EQ(p.Value("birdseye_malformed_messages_total", {{"reason", "unknown_topic"}}), 2);
  EXPECT_EQ(p.Value("birdseye_malformed_messages_total", {{"reason", "bad_parts"}}), 1);
  EXPECT_EQ(p.Value("birdseye_malformed_messages_total", {{"reason", "undecodable"}}), 4);
  EXPECT_EQ(p.Value("birdseye_messages_published_total"), 4500);
  EXPECT_EQ(p.Value("birdseye_world_states_total"), 3000);
  EXPECT_EQ(p.Value("birdseye_detections_total"), 2900);
  EXPECT_EQ(p.Value("birdseye_detections_applied_total"), 2800);
  EXPECT_EQ(p.Value("birdseye_detections_down_weighted_total"), 11);
  EXPECT_EQ(p.Value("birdseye_detections_dropped_total", {{"reason", "rejected"}}), 12);
  EXPECT_EQ(p.Value("birdseye_detections_dropped_total", {{"reason", "too_late"}}), 13);
  EXPECT_EQ(p.Value("birdseye_detections_dropped_total", {{"reason", "unknown_robot"}}), 14);
  EXPECT_EQ(p.Value("birdseye_handovers_total"), 5);
  EXPECT_EQ(p.Value("birdseye_field_events_total"), 6);
  EXPECT_EQ(p.Value("birdseye_recording_bytes_total"), 123456789);
  EXPECT_EQ(p.Value("birdseye_recording_segments_total"), 3);
  EXPECT_EQ(p.Value("birdseye_recording_messages_total"), 5555);
  EXPECT_EQ(p.Value("birdseye_recording_write_errors_total"), 4);
  EXPECT_EQ(p.Value("birdseye_recording_dropped_messages_total"), 321);
  EXPECT_EQ(p.Value("birdseye_recording_outage_seconds_total"), 12.5);
  EXPECT_EQ(p.Value("birdseye_recording_paused"), 1);
  EXPECT_EQ(p.Value("birdseye_recording_buffered_bytes"), 65536);
}

TEST(Metrics, RecorderFaultsReachTheCountersAndTheStatusLine) {
  record::RecorderFaults f;
  EXPECT_EQ(RecordingStatus(f), "");
  f.write_errors = 3;
  f.dropped_messages = 5;
  f.outage_seconds = 12.4;
  f.in_outage = true;
  f.buffered_messages = 340;
  f.buffered_bytes = 9000;
  EXPECT_EQ(RecordingStatus(f), ", recording paused 12 s (340 held, 5 dropped, 3 write errors)");
  RecordingCounters c;
  SetFaults(f, &c);
  EXPECT_EQ(c.write_errors, 3u);
  EXPECT_EQ(c.dropped_messages, 5u);
  EXPECT_EQ(c.outage_seconds, 12.4);
  EXPECT_TRUE(c.paused);
  EXPECT_EQ(c.buffered_bytes, 9000u);
  f.in_outage = false;
  EXPECT_EQ(RecordingStatus(f), ", recording: 3 write errors, 5 dropped, 12 s paused");
}

TEST(Metrics, NoRecordingNoRecordingFamiliesAndAnEmptyStateStillParses) {
  MetricsState s = KnownState();
  s.recording = {};
  const ParsedExposition p = ParseOrFail(RenderMetrics(s));
  EXPECT_FALSE(p.types.count("birdseye_recording_bytes_total"));
  const ParsedExposition empty = ParseOrFail(RenderMetrics(MetricsState{}));
  EXPECT_TRUE(empty.types.count("birdseye_node_up")) << "families are declared before the first node";
  EXPECT_TRUE(empty.Samples("birdseye_node_up").empty());
}

TEST(Metrics, ValuesAndLabelValuesAreWrittenAsTheFormatSays) {
  EXPECT_EQ(FormatMetricValue(std::numeric_limits<double>::quiet_NaN()), "NaN");
  EXPECT_EQ(FormatMetricValue(std::numeric_limits<double>::infinity()), "+Inf");
  EXPECT_EQ(FormatMetricValue(-std::numeric_limits<double>::infinity()), "-Inf");
  EXPECT_EQ(FormatMetricValue(0.1), "0.1");
  EXPECT_EQ(FormatMetricValue(-3), "-3");
  for (const double v : {1e21, 1.0 / 3, -2.5e-12, 123456789.125}) {
    std::string why;
    const auto p = ParseExposition("x " + FormatMetricValue(v) + "\n", &why);
    ASSERT_TRUE(p) << why;
    EXPECT_EQ(p->samples[0].value, v) << "round trip of " << FormatMetricValue(v);
  }
  EXPECT_EQ(EscapeLabelValue("a\\b\"c\nd"), "a\\\\b\\\"c\\nd");
  EXPECT_EQ(EscapeLabelValue("plain ünïcode"), "plain ünïcode");
}

TEST(ExpositionParser, RejectsWhatTheFormatForbids) {
  const std::pair<const char*, const char*> bad[] = {
      {"a 1", "last line without a line feed"},
      {"a 1\na 1\n", "duplicate series"},
      {"a{x=\"1\"} 1\nb 2\na{x=\"2\"} 3\n", "a family split in two groups"},
      {"a 1\n# TYPE a gauge\n", "TYPE after samples"},
      {"# TYPE a gauge\n# TYPE a gauge\na 1\n", "two TYPEs"},
      {"# TYPE a meter\na 1\n", "unknown type"},
      {"1a 1\n", "bad metric name"},
      {"a{1x=\"1\"} 1\n", "bad label name"},
      {"a{x=\"1\",x=\"2\"} 1\n", "label twice"},
      {"a{x=\"1} 1\n", "unterminated value"},
      {"a{x=\"\\t\"} 1\n", "bad escape"},
      {"a{x=1} 1\n", "unquoted value"},
      {"a one\n", "value not a float"},
      {"a nan\n", "NaN spelt wrong"},
      {"a 1 2.5\n", "timestamp not an integer"},
      {"a 1 2 3\n", "text after the timestamp"},
      {"a\n", "no value"},
  };
  for (const auto& [text, what] : bad) {
    std::string why;
    EXPECT_FALSE(ParseExposition(text, &why)) << what << ": " << text;
  }
  std::string why;
  const auto ok = ParseExposition(
      "# a comment\n\n# HELP a x\\\\y\\nz\n# TYPE a counter\n  a{x=\"1\",} 1 1700000000000\na{ x = \"q\\\"\" }\t-Inf\n"
      "# TYPE h histogram\nh_bucket{le=\"+Inf\"} 3\nh_sum 2\nh_count 3\n",
      &why);
  ASSERT_TRUE(ok) << why;
  EXPECT_EQ(ok->helps.at("a"), "x\\y\nz");
  EXPECT_EQ(ok->samples.size(), 5u);
  EXPECT_EQ(ok->samples[0].timestamp_ms, 1700000000000);
  EXPECT_EQ(ok->Value("a", {{"x", "q\""}}), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(ok->FamilyOf("h_sum"), "h");
}

TEST(MetricsBoard, TheLatestPublishedStateIsWhatAReaderGets) {
  MetricsBoard board;
  EXPECT_EQ(board.Latest().now_ns, 0);
  std::thread writer([&] {
    for (int i = 1; i <= 2000; ++i) {
      MetricsState s = KnownState();
      s.now_ns = i;
      s.start_ns = i;  // a torn read would show now_ns != start_ns
      board.Publish(std::move(s));
    }
  });
  int64_t last = 0;
  for (int k = 0; k < 2000; ++k) {
    const MetricsState s = board.Latest();
    EXPECT_EQ(s.now_ns, s.start_ns);
    EXPECT_GE(s.now_ns, last) << "states never go back";
    last = s.now_ns;
  }
  writer.join();
  EXPECT_EQ(board.Latest().now_ns, 2000);
}

}  // namespace
}  // namespace birdseye::aggregator
