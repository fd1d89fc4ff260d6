#include "logtool/log_tool.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/record/recorder.h"
#include "core/wire/schemas.h"
#include "core/wire/wire.h"

namespace birdseye::logtool {
namespace {

namespace fs = std::filesystem;

// A recording of two robots on known paths over 2 s at 10 Hz, in 1 s segments.
std::string MakeRecording() {
  const std::string dir = testing::TempDir() + "logtool_rec";
  fs::remove_all(dir);
  record::RecorderOptions o;
  o.dir = dir;
  o.segment_seconds = 1.0;
  record::Recorder r(o);
  std::string why;
  EXPECT_TRUE(r.Start(&why)) << why;
  const auto s = wire::SchemaFor(wire::SchemaId::kWorldState);
  const int ch = r.AddChannel(wire::kTopicWorld, s.name, s.encoding, s.data);
  for (int64_t i = 0; i < 20; ++i) {
    messages::WorldState w;
    w.t_ns = 1'000'000'000'000 + i * 100'000'000;
    for (int k = 0; k < 2; ++k) {
      messages::Track t;
      t.robot = k ? "r2" : "r1";
      t.x = 0.1 * i + k;
      t.y = 2.0 - 0.05 * i;
      t.yaw = 0.1 * i - k;
      t.state = i == 0 ? messages::TrackState::kTentative : messages::TrackState::kConfirmed;
      w.tracks.push_back(t);
    }
    r.Write(ch, w.t_ns, w.t_ns, wire::Encode(w));
  }
  r.Close();
  EXPECT_EQ(r.segments().size(), 2u);
  return dir;
}

TEST(LogTool, ExportsTumAsEvoReadsIt) {
  const std::string dir = MakeRecording();
  uint64_t errors = 0;
  const auto samples = ReadPoses(Segments(dir), &errors);
  EXPECT_EQ(errors, 0u);
  EXPECT_EQ(samples.size(), 38u);  // the tentative first state is left out
  const std::string out = testing::TempDir() + "r1.tum";
  std::string why;
  ASSERT_TRUE(Export(samples, "tum", "r1", out, &why)) << why;
  std::ifstream in(out);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    double t, x, y, z, qx, qy, qz, qw;
    ASSERT_TRUE(s >> t >> x >> y >> z >> qx >> qy >> qz >> qw) << line;
    const int i = n + 1;
    EXPECT_NEAR(t, 1000.0 + 0.1 * i, 1e-8);  // 9 decimals in the file
    EXPECT_NEAR(x, 0.1 * i, 1e-8);
    EXPECT_NEAR(2 * std::atan2(qz, qw), 0.1 * i, 1e-8);
    EXPECT_NEAR(qx * qx + qy * qy + qz * qz + qw * qw, 1.0, 1e-8);
    ++n;
  }
  EXPECT_EQ(n, 19);
}

TEST(LogTool, EurocCsvAndErrors) {
  const std::string dir = MakeRecording();
  uint64_t errors = 0;
  const auto samples = ReadPoses(Segments(dir), &errors);
  std::string why;
  ASSERT_TRUE(Export(samples, "euroc", "r2", testing::TempDir() + "r2.csv", &why)) << why;
  std::ifstream euroc(testing::TempDir() + "r2.csv");
  std::string header, first;
  std::getline(euroc, header);
  std::getline(euroc, first);
  EXPECT_EQ(header.rfind("#timestamp [ns]", 0), 0u);
  EXPECT_EQ(first.rfind("1000100000000,1.1", 0), 0u) << first;
  ASSERT_TRUE(Export(samples, "csv", "", testing::TempDir() + "all.csv", &why)) << why;
  EXPECT_FALSE(Export(samples, "tum", "", testing::TempDir() + "x.tum", &why));
  EXPECT_NE(why.find("robots in the log: r1, r2"), std::string::npos) << why;
  EXPECT_FALSE(Export(samples, "kitti", "r1", testing::TempDir() + "x", &why));
  EXPECT_FALSE(Export(samples, "tum", "r9", testing::TempDir() + "x", &why));
  EXPECT_TRUE(Segments("/nonexistent").empty());
}

TEST(LogTool, OptionsOutOfRangeAreNamed) {
  std::string why;
  ReplayOptions r;
  EXPECT_TRUE(r.Check(&why)) << why;
  for (double speed : {0.0, -1.0, std::nan("")}) {
    r.speed = speed;
    EXPECT_FALSE(r.Check(&why)) << speed;
    EXPECT_NE(why.find("--speed"), std::string::npos) << why;
  }
  r.speed = 2;
  r.endpoint = "";
  EXPECT_FALSE(r.Check(&why));
  EXPECT_NE(why.find("--publish"), std::string::npos) << why;
  ExportOptions e;
  e.format = "tum";
  e.out = "x.tum";
  EXPECT_TRUE(e.Check(&why)) << why;
  e.format = "kitti";
  EXPECT_FALSE(e.Check(&why));
  EXPECT_NE(why.find("--format: expected tum, euroc or csv, got 'kitti'"), std::string::npos) << why;
  e.format = "csv";
  e.source = "odometry";
  EXPECT_FALSE(e.Check(&why));
  EXPECT_NE(why.find("--source"), std::string::npos) << why;
  e.source = "belief";
  e.out = "";
  EXPECT_FALSE(e.Check(&why));
  EXPECT_NE(why.find("--out"), std::string::npos) << why;
}

TEST(LogTool, EventsRefusesAnUnknownKindNamingTheKnownOnes) {
  const std::string dir = MakeRecording();
  std::vector<std::string> args = {"birdseye-log", "events", dir, "--kind", "line_crossing", "--log-level", "off"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  testing::internal::CaptureStderr();
  const int status = RunLogTool(static_cast<int>(argv.size()), argv.data());
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, 2);
  EXPECT_NE(err.find("--kind: unknown event kind 'line_crossing', expected one of zone_stale"), std::string::npos) << err;
  EXPECT_NE(err.find("line_cross"), std::string::npos) << err;
}

TEST(PoseSource, NamesRoundTripAndOthersAreRefused) {
  for (PoseSource s : {PoseSource::kWorld, PoseSource::kTrack, PoseSource::kBelief}) EXPECT_EQ(ParsePoseSource(ToString(s)), s);
  EXPECT_EQ(ToString(PoseSource::kTrack), "track");
  EXPECT_FALSE(ParsePoseSource("World"));
  EXPECT_FALSE(ParsePoseSource(""));
}

}  // namespace
}  // namespace birdseye::logtool
