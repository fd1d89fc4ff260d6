// The sim: source as the node gets it: through OpenSource and the plugin birdseye-source-sim.so
// in the build tree (this test links the scene helpers to write its files, not the plugin's
// source), the plugin search's errors, and how a sim: file's kind is read.
#include "sim/sim_source.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "sim/world.h"

namespace birdseye::sim {
namespace {

namespace fs = std::filesystem;
using node::OpenSource;
using node::SourceResult;

fs::path MakeDir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void Write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// A small scene file, as birdseye-sim zone writes it.
std::string SmallScene(const fs::path& dir) {
  ZoneSceneOptions o;
  o.width = 160;
  o.height = 90;
  o.robots = 1;
  o.render.supersample = 1;
  const std::string path = (dir / "scene.yaml").string();
  SaveSceneOptions(path, o);
  return path;
}

// The ConfigError's message, or "" when `f` throws none.
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const util::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SimSource, RendersTheSceneFileFramesWithSimTimestamps) {
  const fs::path dir = MakeDir("sim_source");
  sim::ZoneSceneOptions o;
  o.width = 320;
  o.height = 180;
  o.fps = 20;
  o.render.supersample = 1;
  sim::SaveSceneOptions((dir / "scene.yaml").string(), o);
  auto source = OpenSource("sim:" + (dir / "scene.yaml").string() + "?frames=3", {});
  int n = 0;
  for (SourceResult r = source->Next(); r.status != SourceResult::Status::kEnd; r = source->Next(), ++n) {
    ASSERT_EQ(r.status, SourceResult::Status::kFrame);
    EXPECT_EQ(r.frame.gray.cols, 320);
    EXPECT_EQ(r.frame.t_capture_ns, n * 50'000'000);
  }
  EXPECT_EQ(n, 3);
  EXPECT_THROW(OpenSource("sim:" + (dir / "scene.yaml").string() + "?frames=abc", {}), util::ConfigError);
  EXPECT_THROW(OpenSource("sim:" + (dir / "scene.yaml").string() + "?zone=zone1", {}), util::ConfigError);
}

TEST(SimSource, ABumpMovesTheCameraFromItsTimeOn) {
  const fs::path dir = MakeDir("sim_bump");
  ZoneSceneOptions o;
  o.width = 320;
  o.height = 180;
  o.fps = 10;
  o.render.supersample = 1;
  SaveSceneOptions((dir / "still.yaml").string(), o);
  o.bumps.push_back({0.25, "", 0.05, 0, 0, 0, 0, 1.0});  // from frame 3 on: 5 cm along x, 1 degree of yaw
  SaveSceneOptions((dir / "bumped.yaml").string(), o);
  auto still = OpenSource("sim:" + (dir / "still.yaml").string() + "?frames=5", {});
  auto bumped = OpenSource("sim:" + (dir / "bumped.yaml").string() + "?frames=5", {});
  const ZoneScene scene = MakeZoneScene(o);
  for (int k = 0; k < 5; ++k) {
    const SourceResult a = still->Next(), b = bumped->Next();
    ASSERT_EQ(b.status, SourceResult::Status::kFrame);
    const double diff = cv::norm(a.frame.gray, b.frame.gray, cv::NORM_L1);
    if (k < 3) EXPECT_EQ(diff, 0) << "frame " << k;
    else EXPECT_GT(diff, 0) << "frame " << k;
    // Exactly the frame the renderer draws from the true pose of the moment.
    const double t = k / o.fps;
    const ZoneRenderer truth(scene.camera, TruePoseAt(scene, t), scene.layout, o.render);
    EXPECT_EQ(cv::norm(truth.Render(RobotsAt(scene, t), k), b.frame.gray, cv::NORM_L1), 0) << "frame " << k;
  }
}

TEST(SimSource, AWorldNeedsOneOfItsCamerasByName) {
  const fs::path dir = MakeDir("sim_world");
  sim::WorldOptions o;
  o.width = 192;
  o.height = 120;
  o.render.supersample = 1;
  const std::string path = (dir / "world.yaml").string();
  sim::SaveWorldOptions(path, o);
  try {
    OpenSource("sim:" + path + "?zone=zone9", {});
    ADD_FAILURE() << "no error";
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("zone: a world source needs zone=NAME of one of its 6 cameras"), std::string::npos)
        << e.what();
  }
  auto source = OpenSource("sim:" + path + "?zone=zone2&frames=2", {});
  EXPECT_EQ(source->Describe(), "sim:" + path);
  for (int n = 0; n < 2; ++n) {
    const SourceResult r = source->Next();
    ASSERT_EQ(r.status, SourceResult::Status::kFrame);
    EXPECT_EQ(r.frame.gray.cols, 192);
    EXPECT_EQ(r.frame.t_capture_ns, n * 100'000'000);  // 10 Hz
  }
  EXPECT_EQ(source->Next().status, SourceResult::Status::kEnd);
}

TEST(SimSource, LogsFromThePluginReachTheNodesLogger) {
  const std::string scene = SmallScene(MakeDir("sim_log"));
  std::ostringstream lines;
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", std::make_shared<spdlog::sinks::ostream_sink_st>(lines)));
  auto source = OpenSource("sim:" + scene + "?frames=1", {});
  spdlog::set_default_logger(previous);
  EXPECT_NE(lines.str().find("sim: zone scene " + scene + ", 1 robots"), std::string::npos) << lines.str();
}

TEST(SourcePlugin, MissingPluginNamesTheSourceAndEveryFolderSearched) {
  const fs::path empty = MakeDir("plugin_empty"), other = MakeDir("plugin_other");
  const std::string scene = SmallScene(MakeDir("plugin_scene"));
  node::SourceOptions o;
  o.plugin_dirs = {empty.string(), other.string()};
  const std::string text = "sim:" + scene + "?frames=2";
  EXPECT_EQ(ErrorOf([&] { OpenSource(text, o); }),
            text + ": sim: needs the simulator plugin birdseye-source-sim.so (package birdseye-tools); searched: " + empty.string() +
                ", " + other.string());
  // A bad parameter is reported as such, before the plugin is looked for.
  EXPECT_NE(ErrorOf([&] { OpenSource("sim:" + scene + "?frames=x", o); }).find("frames: expected a frame count"), std::string::npos);
  // A file of that name that is no shared object: the loader's reason.
  Write(other / "birdseye-source-sim.so", "not an ELF file\n");
  EXPECT_NE(ErrorOf([&] { OpenSource(text, o); }).find("sim: cannot load the plugin " + (other / "birdseye-source-sim.so").string()),
            std::string::npos);
}

TEST(SourcePlugin, TheEnvironmentsFolderComesFirstThenTheInstallAndBuildFolders) {
  ASSERT_EQ(setenv("BIRDSEYE_PLUGIN_DIR", "/nowhere/plugins", 1), 0);
  const auto dirs = node::SourcePluginDirs();
  unsetenv("BIRDSEYE_PLUGIN_DIR");
  ASSERT_GE(dirs.size(), 3u);
  EXPECT_EQ(dirs.front(), "/nowhere/plugins");
  const fs::path exe_prefix = fs::read_symlink("/proc/self/exe").parent_path().parent_path();
  EXPECT_EQ(dirs[1], (exe_prefix / "lib" / "birdseye").string());
  EXPECT_EQ(node::SourcePluginDirs().front(), dirs[1]);
  EXPECT_EQ(node::SourcePluginFile(node::SourceKind::kSim), "birdseye-source-sim.so");
  // The build tree's folder is on the list and holds the plugin this test runs with.
  bool found = false;
  for (const auto& d : dirs) found = found || fs::exists(fs::path(d) / "birdseye-source-sim.so");
  EXPECT_TRUE(found);
}

TEST(SimFileKind, ReadFromTheKindKeyNotFromTheText) {
  const fs::path dir = MakeDir("sim_kind");
  Write(dir / "comment.yaml", "# kind: world\nwidth: 160\n");
  Write(dir / "string.yaml", "width: 160\nnote: \"kind: world\"\n");
  Write(dir / "world.yaml", "kind: world\nzones_x: 2\n");
  Write(dir / "other.yaml", "kind: galaxy\n");
  Write(dir / "broken.yaml", "width: [160, 90\n");
  Write(dir / "list.yaml", "- kind: world\n");
  EXPECT_EQ(LoadSimFileKind((dir / "comment.yaml").string()), SimFileKind::kScene);
  EXPECT_EQ(LoadSimFileKind((dir / "string.yaml").string()), SimFileKind::kScene);
  EXPECT_EQ(LoadSimFileKind((dir / "world.yaml").string()), SimFileKind::kWorld);
  EXPECT_EQ(ErrorOf([&] { LoadSimFileKind((dir / "other.yaml").string()); }),
            (dir / "other.yaml").string() + ": kind: expected 'world' (a world file) or no kind (a zone scene file), got 'galaxy'");
  EXPECT_EQ(ErrorOf([&] { LoadSimFileKind((dir / "broken.yaml").string()); }).rfind((dir / "broken.yaml").string() + ": ", 0), 0u);
  EXPECT_EQ(ErrorOf([&] { LoadSimFileKind((dir / "list.yaml").string()); }).rfind((dir / "list.yaml").string() + ": ", 0), 0u);
  EXPECT_EQ(ErrorOf([&] { LoadSimFileKind((dir / "missing.yaml").string()); }).rfind((dir / "missing.yaml").string() + ": ", 0), 0u);
  EXPECT_NE(ErrorOf([&] { OpenSource("sim:/nonexistent/scene.yaml", {}); }).find("/nonexistent/scene.yaml: file not found"), std::string::npos);
  // A scene file whose comment reads "kind: world" opens as the scene it is.
  const std::string scene = SmallScene(dir);
  std::ofstream(scene, std::ios::app) << "# kind: world\n";
  auto source = OpenSource("sim:" + scene + "?frames=1", {});
  const SourceResult r = source->Next();
  ASSERT_EQ(r.status, SourceResult::Status::kFrame);
  EXPECT_EQ(r.frame.gray.cols, 160);
}

// A rolling-shutter scene with an exposure: frames stamped at the start of row 0's exposure
// (k / fps), carrying the exposure, each row rendered at its own instants, as the renderer does.
TEST(SimSource, StampsFramesByTheTimingContractAndGivesTheExposure) {
  const fs::path dir = MakeDir("sim_rolling");
  ZoneSceneOptions o;
  o.width = 320;
  o.height = 180;
  o.fps = 10;
  o.max_speed = 1.8;
  o.readout_time_s = 0.025;
  o.render.supersample = 1;
  o.render.exposure_s = 0.004;
  o.render.exposure_samples = 4;
  SaveSceneOptions((dir / "scene.yaml").string(), o);
  auto source = OpenSource("sim:" + (dir / "scene.yaml").string() + "?frames=3", {});
  const ZoneScene scene = MakeZoneScene(o);
  EXPECT_EQ(scene.camera.readout_time_s, 0.025);
  const ZoneRenderer truth(scene.camera, scene.polygon_from_camera, scene.layout, scene.options.render);
  for (int k = 0; k < 3; ++k) {
    const SourceResult r = source->Next();
    ASSERT_EQ(r.status, SourceResult::Status::kFrame);
    EXPECT_EQ(r.frame.t_capture_ns, k * 100'000'000);
    EXPECT_EQ(r.frame.exposure_s, 0.004);
    const double t = k / o.fps;
    EXPECT_EQ(cv::norm(truth.Render([&](double at) { return RobotsAt(scene, at); }, t, k), r.frame.gray, cv::NORM_L1), 0);
    // The robots moved within the frame: not the frame of robots frozen at its timestamp.
    EXPECT_GT(cv::norm(truth.Render(RobotsAt(scene, t), k), r.frame.gray, cv::NORM_L1), 0);
  }
}

}  // namespace
}  // namespace birdseye::sim
