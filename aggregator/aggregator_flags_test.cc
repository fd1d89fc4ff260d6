#include "aggregator/aggregator_flags.h"

#include <cstdio>
#include <fstream>

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include "aggregator/app.h"
#include "core/util/config_error.h"

namespace birdseye::aggregator {
namespace {

// Parses args (after the program name) into options; returns false on a CLI11 error.
bool Parse(std::vector<std::string> args, AggregatorOptions* o, const std::string& file = "") {
  CLI::App app;
  AggregatorFlags flags(&app, o);
  if (!file.empty()) args.insert(args.end(), {"--tracker-options", file});
  std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
  try {
    app.parse(args);
  } catch (const CLI::ParseError&) {
    return false;
  }
  flags.ApplyFile();
  return true;
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(AggregatorFlags, EveryFlagSetsItsFieldAndDefaultsStay) {
  AggregatorOptions o;
  ASSERT_TRUE(Parse({"--accel-sigma", "3.5", "--reject-chi2", "50", "--confirm-updates", "5", "--stale-after", "4",
                     "--max-step", "0.25", "--min-position-sigma", "0.02"},
                    &o));
  EXPECT_EQ(o.tracker.accel_sigma, 3.5);
  EXPECT_EQ(o.tracker.reject_chi2, 50);
  EXPECT_EQ(o.confirm_updates, 5);
  EXPECT_EQ(o.stale_after_s, 4);
  EXPECT_EQ(o.field_events.max_step_s, 0.25);
  EXPECT_EQ(o.tracker.min_position_sigma, 0.02);
  const AggregatorOptions defaults;
  EXPECT_EQ(o.tracker.gate_chi2, defaults.tracker.gate_chi2);
  EXPECT_EQ(o.lost_after_s, defaults.lost_after_s);
  EXPECT_FALSE(Parse({"--confirm-updates", "two"}, &o));
}

TEST(AggregatorFlags, TheFileSetsWhatTheFlagsDoNotGive) {
  const std::string file = WriteFile("tracker.yaml", "# tuned offline\naccel_sigma: 4.0\ngate_chi2: 20\nconfirm_updates: 2\n");
  AggregatorOptions o;
  ASSERT_TRUE(Parse({"--accel-sigma", "1.5"}, &o, file));
  EXPECT_EQ(o.tracker.accel_sigma, 1.5);  // the flag wins
  EXPECT_EQ(o.tracker.gate_chi2, 20);
  EXPECT_EQ(o.confirm_updates, 2);
}

TEST(AggregatorFlags, BadFilesNameTheFileAndKey) {
  AggregatorOptions o;
  const std::string unknown = WriteFile("unknown.yaml", "accel_sigma: 2\ngate: 3\n");
  try {
    Parse({}, &o, unknown);
    FAIL() << "an unknown key was accepted";
  } catch (const util::ConfigError& e) {
    EXPECT_EQ(e.file(), unknown);
    EXPECT_EQ(e.field(), "gate");
    EXPECT_NE(std::string(e.what()).find("gate_chi2"), std::string::npos) << e.what();
  }
  const std::string bad = WriteFile("bad.yaml", "confirm_updates: many\n");
  try {
    Parse({}, &o, bad);
    FAIL() << "a bad value was accepted";
  } catch (const util::ConfigError& e) {
    EXPECT_EQ(e.field(), "confirm_updates");
  }
  EXPECT_THROW(Parse({}, &o, testing::TempDir() + "missing.yaml"), util::ConfigError);
}

TEST(AggregatorFlags, DescribeListsTheEffectiveValues) {
  AggregatorOptions o;
  o.tracker.gate_chi2 = 20;
  o.confirm_updates = 4;
  const std::string d = DescribeAggregatorOptions(o);
  EXPECT_NE(d.find("accel-sigma=2 "), std::string::npos) << d;
  EXPECT_NE(d.find("gate-chi2=20 "), std::string::npos) << d;
  EXPECT_NE(d.find("confirm-updates=4 "), std::string::npos) << d;
  EXPECT_NE(d.find("max-step=1"), std::string::npos) << d;
}

// Each Check names the option as typed and its range.
TEST(AggregatorFlags, ChecksNameTheOption) {
  auto why_of = [](auto options) {
    std::string why;
    EXPECT_FALSE(options.Check(&why));
    return why;
  };
  AggregatorOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.tracker.reject_chi2 = 10;  // below the gate
  EXPECT_EQ(why_of(o).rfind("--reject-chi2", 0), 0u) << why_of(o);
  o = {};
  o.lost_after_s = 0.1;
  EXPECT_EQ(why_of(o).rfind("--lost-after", 0), 0u);
  o = {};
  o.confirm_updates = 0;
  EXPECT_EQ(why_of(o).rfind("--confirm-updates", 0), 0u);
  o = {};
  o.field_events.max_step_s = 0;
  EXPECT_EQ(why_of(o).rfind("--max-step", 0), 0u);
  o = {};
  o.tracker.reorder_window_s = -1;
  EXPECT_EQ(why_of(o).rfind("--reorder-window", 0), 0u);
  IngestRouterOptions r;
  r.scene_rate_hz = 0;
  EXPECT_EQ(why_of(r).rfind("--scene-rate", 0), 0u);
  AppOptions a;
  EXPECT_EQ(why_of(a).rfind("--field", 0), 0u);
  a.field_path = "field.yaml";
  a.rate_hz = 0;
  EXPECT_EQ(why_of(a).rfind("--rate", 0), 0u);
  a.rate_hz = 30;
  a.core.stale_after_s = 0;
  EXPECT_EQ(why_of(a).rfind("--stale-after", 0), 0u);
  a.core = {};
  a.record_keep = -1;
  EXPECT_EQ(why_of(a).rfind("--keep", 0), 0u);
  a.record_keep = 0;
  EXPECT_TRUE(a.Check(&why)) << why;
  EXPECT_NE(DescribeAppOptions(a).find("birdseye-aggregator: field=field.yaml listen=tcp://*:5555"), std::string::npos);
  EXPECT_NE(DescribeAppOptions(a).find(" compression=zstd keep=0 max-bytes=0 "), std::string::npos) << DescribeAppOptions(a);
}

}  // namespace
}  // namespace birdseye::aggregator
