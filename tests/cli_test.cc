// The command-line tools as a user runs them: the one-zone chain end to end, and bad input
// (missing files, malformed YAML, unknown lens model, a tag id listed twice, an unreadable image,
// a zone whose image size differs from the frames), each a clear error naming the file and
// field, a non-zero exit status, and no crash; bad options exit 2 naming the option.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/shell.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;

using testing_util::Outcome;
using testing_util::Shell;

std::string Bin(const std::string& name) { return testing_util::FindBin(name, {"node", "calib", "sim", "demo", "logtool", "fleet"}); }


void Write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

class Cli : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(testing::TempDir()) / "birdseye_cli";
    fs::remove_all(dir_);
    const Outcome sim = Shell(Bin("birdseye-sim") + " zone --out " + dir_.string() +
                            " --frames 8 --views 14 --noise 1 --blur 0.5 --supersample 3");
    ASSERT_EQ(sim.status, 0) << sim.output;
  }
  static std::string D(const std::string& name) { return (dir_ / name).string(); }
  static fs::path dir_;
};
fs::path Cli::dir_;

TEST_F(Cli, OneZoneChainEndToEndWithinOneMillimetre) {
  const Outcome intr = Shell(Bin("birdseye-calib") + " intrinsics --images " + D("calib") +
                           " --board chessboard --cols 9 --rows 6 --square 0.04 --out " + D("camera.yaml"));
  ASSERT_EQ(intr.status, 0) << intr.output;
  EXPECT_NE(intr.output.find("RMS"), std::string::npos);
  EXPECT_NE(intr.output.find("[14/14]"), std::string::npos) << "progress per view";
  const Outcome zone = Shell(Bin("birdseye-calib") + " zone --camera " + D("camera.yaml") + " --field " + D("field.yaml") +
                           " --image " + D("floor.png") + " --out " + D("zone.yaml") + " --overlay " + D("overlay.png"));
  ASSERT_EQ(zone.status, 0) << zone.output;
  EXPECT_NE(zone.output.find("rms_mm"), std::string::npos) << "per-tag residuals";
  const cv::Mat overlay = cv::imread(D("overlay.png"));
  ASSERT_FALSE(overlay.empty());
  EXPECT_EQ(overlay.cols, 1280);
  const Outcome node = Shell(Bin("birdseye-node") + " --zone " + D("zone.yaml") + " --field " + D("field.yaml") +
                           " --source images:" + D("frames") + " --output jsonl:" + D("det.jsonl"));
  ASSERT_EQ(node.status, 0) << node.output;
  // One line per frame with the documented fields.
  std::ifstream lines(D("det.jsonl"));
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["frame"].get<int>(), count);
    EXPECT_EQ(j["source"].get<std::string>(), "frame_0000" + std::to_string(count) + ".png");
    for (const auto& d : j["detections"]) {
      EXPECT_TRUE(d.contains("tag") && d.contains("robot") && d.contains("x") && d.contains("y") && d.contains("yaw"));
      EXPECT_EQ(d["cov"].size(), 4u);
      EXPECT_GT(d["cov"][0].get<double>(), 0);
    }
    ++count;
  }
  EXPECT_EQ(count, 8);
  const Outcome score = Shell(Bin("birdseye-sim") + " score --truth " + D("truth/robots.jsonl") + " --detections " +
                            D("det.jsonl") + " --json " + D("score.json"));
  ASSERT_EQ(score.status, 0) << score.output;
  const auto summary = nlohmann::json::parse(std::ifstream(D("score.json")));
  EXPECT_EQ(summary["all"]["detected"], summary["all"]["in_view"]);
  EXPECT_GE(summary["all"]["in_view"].get<int>(), 20);
  EXPECT_LT(summary["all"]["mean_mm"].get<double>(), 1.0) << score.output;
}

// Every bad input: non-zero exit, no crash, and the message names the file and what was wrong.
void ExpectError(const Outcome& o, int status, const std::vector<std::string>& needles) {
  EXPECT_EQ(o.status, status) << o.output;
  EXPECT_LT(o.status, 128) << "crashed: " << o.output;
  for (const auto& n : needles) EXPECT_NE(o.output.find(n), std::string::npos) << "missing '" << n << "' in: " << o.output;
}

TEST_F(Cli, NodeBadInput) {
  const std::string node = Bin("birdseye-node");
  const std::string good = " --zone " + D("truth/zone.yaml") + " --field " + D("field.yaml");
  ExpectError(Shell(node + " --zone /nonexistent/zone.yaml --field " + D("field.yaml") + " --source images:" + D("frames")),
              2, {"/nonexistent/zone.yaml", "file not found"});
  Write(dir_ / "malformed.yaml", "floor_tags: [ {id: 1, size: 0.1\n");
  ExpectError(Shell(node + " --zone " + D("truth/zone.yaml") + " --field " + D("malformed.yaml") + " --source images:" + D("frames")),
              2, {D("malformed.yaml"), "malformed YAML at line"});
  Write(dir_ / "twice.yaml", "floor_tags:\n  - {id: 4, size: 0.1, x: 0, y: 0}\nrobots:\n  - {name: a, tag: 4, size: 0.1, height: 0.1}\n");
  ExpectError(Shell(node + " --zone " + D("truth/zone.yaml") + " --field " + D("twice.yaml") + " --source images:" + D("frames")),
              2, {D("twice.yaml"), "robots[0].tag", "listed twice"});
  // A zone file with an unknown lens model.
  std::ifstream in(D("truth/zone.yaml"));
  std::string zone_text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Write(dir_ / "zone_mei.yaml", std::regex_replace(zone_text, std::regex("model: pinhole"), "model: mei"));
  ExpectError(Shell(node + " --zone " + D("zone_mei.yaml") + " --field " + D("field.yaml") + " --source images:" + D("frames")),
              2, {D("zone_mei.yaml"), "camera.model", "unknown lens model 'mei'"});
  // A zone calibrated for another image size than the frames.
  Write(dir_ / "zone_small.yaml", std::regex_replace(zone_text, std::regex("image_width: 1280"), "image_width: 640"));
  ExpectError(Shell(node + " --zone " + D("zone_small.yaml") + " --field " + D("field.yaml") + " --source images:" + D("frames")),
              2, {D("zone_small.yaml"), "camera.image_width", "640x720", "1280x720"});
  ExpectError(Shell(node + good + " --source ftp:somewhere"), 2, {"unknown source kind 'ftp'"});
  ExpectError(Shell(node + good + " --source images:/nonexistent/frames"), 2, {"/nonexistent/frames", "folder not found"});
  ExpectError(Shell(node + good + " --source images:" + D("frames") + " --mapping magic"), 2, {"--mapping", "magic"});
}

TEST_F(Cli, NodeUnreadableImageIsNamedSkippedAndTheRestKept) {
  const fs::path frames = dir_ / "frames_bad";
  fs::create_directories(frames);
  fs::copy_file(dir_ / "frames" / "frame_00000.png", frames / "a.png", fs::copy_options::overwrite_existing);
  Write(frames / "b.png", "this is not a png");
  fs::copy_file(dir_ / "frames" / "frame_00001.png", frames / "c.png", fs::copy_options::overwrite_existing);
  const Outcome o = Shell(Bin("birdseye-node") + " --zone " + D("truth/zone.yaml") + " --field " + D("field.yaml") +
                        " --source images:" + frames.string() + " --output jsonl:" + D("bad.jsonl"));
  ExpectError(o, 3, {(frames / "b.png").string(), "unreadable image"});
  std::ifstream lines(D("bad.jsonl"));
  std::vector<std::string> sources;
  std::string line;
  while (std::getline(lines, line)) sources.push_back(nlohmann::json::parse(line)["source"]);
  EXPECT_EQ(sources, (std::vector<std::string>{"a.png", "c.png"}));
}

// Occurrences of needle in text.
size_t Count(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

TEST_F(Cli, NodeManyUnreadableFramesAreOneErrorLineAndCountedInTheSummary) {
  // 40 unreadable frames in well under 10 s: the first is logged, the rest only counted.
  const fs::path frames = dir_ / "frames_flood";
  fs::create_directories(frames);
  fs::copy_file(dir_ / "frames" / "frame_00000.png", frames / "a.png", fs::copy_options::overwrite_existing);
  for (int i = 0; i < 40; ++i) Write(frames / ("b" + std::to_string(100 + i) + ".png"), "this is not a png");
  const Outcome o = Shell(Bin("birdseye-node") + " --zone " + D("truth/zone.yaml") + " --field " + D("field.yaml") +
                          " --source images:" + frames.string() + " --output ''");
  EXPECT_EQ(o.status, 3) << o.output;
  EXPECT_EQ(Count(o.output, "unreadable image"), 1u) << o.output;
  EXPECT_EQ(Count(o.output, "[error]"), 1u) << o.output;
  EXPECT_NE(o.output.find("done: 1 frames, 3 robot detections, 40 unreadable"), std::string::npos) << o.output;
}

TEST_F(Cli, ALiveSourceThatEndsExitsFourAFileSourceZero) {
  const std::string node = Bin("birdseye-node") + " --zone " + D("truth/zone.yaml") + " --field " + D("field.yaml") +
                           " --output '' --decimate 4 --source ";
  const std::string gst = "'gst:videotestsrc num-buffers=3 ! video/x-raw,width=1280,height=720,format=GRAY8 ! videoconvert ! appsink?reopen=0'";
  const Outcome live = Shell(node + gst);
  EXPECT_EQ(live.status, 4) << live.output;
  EXPECT_NE(live.output.find("source ended"), std::string::npos) << live.output;
  const Outcome enough = Shell(node + gst + " --max-frames 2");
  EXPECT_EQ(enough.status, 0) << "--max-frames reached is a success: " << enough.output;
  const Outcome file = Shell(node + "images:" + D("frames"));
  EXPECT_EQ(file.status, 0) << file.output;
  EXPECT_EQ(file.output.find("source ended"), std::string::npos) << file.output;
  const Outcome help = Shell(Bin("birdseye-node") + " --help");
  EXPECT_NE(help.output.find("4 a live source (camera:, gst:) ended"), std::string::npos) << help.output;
}

TEST_F(Cli, StartUpErrorsCarryTheErrPriorityOnlyWhenStderrIsTheJournal) {
  // systemd's StandardError=journal: JOURNAL_STREAM names stderr's device:inode. Here stderr is
  // a file, and the variable names that file (as journald's stream would be named), or nothing.
  const std::string err = D("stderr.txt");
  auto run = [&](const std::string& command, bool journal) {
    Shell(": > " + err + "; { " + (journal ? "JOURNAL_STREAM=$(stat -c %d:%i " + err + ") " : "") + command + " 2>>" + err + "; }");
    // The error line (info lines such as the options' echo may come before it).
    std::ifstream in(err);
    for (std::string line; std::getline(in, line);) {
      if (line.find(": error: ") != std::string::npos) return line;
    }
    return std::string("(no error line)");
  };
  const std::string node = Bin("birdseye-node");
  const std::string bad_zone = node + " --zone /nonexistent/zone.yaml --field " + D("field.yaml") + " --source images:" + D("frames");
  EXPECT_EQ(run(bad_zone, true).rfind("<3>birdseye-node: error: /nonexistent/zone.yaml", 0), 0u) << run(bad_zone, true);
  EXPECT_EQ(run(bad_zone, false).rfind("birdseye-node: error: /nonexistent/zone.yaml", 0), 0u) << run(bad_zone, false);
  const std::string bad_flag = node + " --bogus";  // util::RunTool's parse error
  EXPECT_EQ(run(bad_flag, true).rfind("<3>birdseye-node: error: ", 0), 0u) << run(bad_flag, true);
  EXPECT_EQ(run(bad_flag, false).rfind("birdseye-node: error: ", 0), 0u) << run(bad_flag, false);
  const std::string bad_range = node + " --zone z --field f --source images:x --queue-limit 0";  // NodeOptions::Check
  EXPECT_EQ(run(bad_range, true).rfind("<3>birdseye-node: error: --queue-limit", 0), 0u) << run(bad_range, true);
  // The other programs' own error lines (not through util::RunTool) follow the same rule.
  for (const auto& [command, head] : std::vector<std::pair<std::string, std::string>>{
           {Bin("birdseye-log") + " info /nonexistent/log", "birdseye-log: error: /nonexistent/log: no MCAP"},
           {Bin("birdseye-log") + " refuse /nonexistent/log --field " + D("field.yaml") + " --out " + D("refused"), "birdseye-log: error: "},
           {Bin("birdseye-demo") + " --zones 0", "birdseye-demo: error: --zones"},
           {Bin("birdseye-fleet") + " status --aggregator tcp://127.0.0.1:9 --listen 0.2", "birdseye-fleet: error: "}}) {
    EXPECT_EQ(run(command, true).rfind("<3>" + head, 0), 0u) << command << ": " << run(command, true);
    EXPECT_EQ(run(command, false).rfind(head, 0), 0u) << command << ": " << run(command, false);
  }
}

TEST_F(Cli, CalibAndSimBadInput) {
  const std::string calib = Bin("birdseye-calib");
  Write(dir_ / "cam_mei.yaml",
        "image_width: 1280\nimage_height: 720\ncamera_matrix: {rows: 3, cols: 3, data: [900, 0, 640, 0, 900, 360, 0, 0, 1]}\n"
        "distortion_model: mei\n");
  ExpectError(Shell(calib + " zone --camera " + D("cam_mei.yaml") + " --field " + D("field.yaml") + " --image " + D("floor.png") +
                  " --out " + D("z.yaml")),
              2, {D("cam_mei.yaml"), "distortion_model", "unknown lens model 'mei'"});
  ExpectError(Shell(calib + " zone --camera " + D("truth/camera.yaml") + " --field " + D("field.yaml") + " --image " +
                  D("nothere.png") + " --out " + D("z.yaml")),
              2, {D("nothere.png"), "image not found"});
  Write(dir_ / "garbage.png", "not an image at all");
  ExpectError(Shell(calib + " zone --camera " + D("truth/camera.yaml") + " --field " + D("field.yaml") + " --image " +
                  D("garbage.png") + " --out " + D("z.yaml")),
              2, {D("garbage.png"), "unreadable image"});
  ExpectError(Shell(calib + " intrinsics --images /nonexistent/views --out " + D("c.yaml")), 2,
              {"/nonexistent/views", "not found"});
  ExpectError(Shell(calib + " intrinsics --images " + D("calib") + " --model mei --out " + D("c.yaml")), 2,
              {"--model", "unknown lens model 'mei'"});
  Write(dir_ / "bad.jsonl", "{\"frame\": 0}\n{not json\n");
  ExpectError(Shell(Bin("birdseye-sim") + " score --truth " + D("truth/robots.jsonl") + " --detections " + D("bad.jsonl")), 2,
              {D("bad.jsonl"), "line 2", "not valid JSON"});
}

// Options out of range: exit 2 at once with "PROGRAM: error:" and the option as typed, before
// any file is read or process started.
TEST_F(Cli, CalibAndDemoBadOptionsExitTwoNamingTheOption) {
  const std::string intr = Bin("birdseye-calib") + " intrinsics --images " + D("calib") + " --out " + D("c.yaml");
  ExpectError(Shell(intr + " --square -0.04"), 2, {"birdseye-calib: error: --square must be within (0, 1] m, got -0.04"});
  ExpectError(Shell(intr + " --cols 1"), 2, {"birdseye-calib: error:", "--cols", "2..100"});
  ExpectError(Shell(intr + " --format xml"), 2, {"birdseye-calib: error:", "--format", "opencv or ros"});
  ExpectError(Shell(intr + " --board charuco --square 0.04 --marker 0.05"), 2, {"birdseye-calib: error:", "--marker"});
  ExpectError(Shell(intr + " --board charuco --dictionary DICT_9X9_1"), 2, {"--dictionary", "DICT_9X9_1"});
  ExpectError(Shell(intr + " --square abc"), 2, {"birdseye-calib: error:", "--square"});  // not a number
  ExpectError(Shell(Bin("birdseye-calib") + " --log-level loud intrinsics --images " + D("calib") + " --out " + D("c.yaml")), 2,
              {"birdseye-calib: error: --log-level", "loud"});
  const std::string zone = Bin("birdseye-calib") + " zone --camera " + D("truth/camera.yaml") + " --field " + D("field.yaml") +
                           " --image " + D("floor.png") + " --out " + D("z.yaml");
  ExpectError(Shell(zone + " --inlier-px 0"), 2, {"birdseye-calib: error: --inlier-px must be within (0, 50] px, got 0"});
  ExpectError(Shell(zone + " --decimate 0"), 2, {"birdseye-calib: error:", "--decimate"});
  ExpectError(Shell(zone + " --name ''"), 2, {"birdseye-calib: error:", "--name"});
  EXPECT_FALSE(fs::exists(D("z.yaml"))) << "nothing written";
  const std::string demo = Bin("birdseye-demo") + " --out " + D("demo_never");
  ExpectError(Shell(demo + " --zones 0"), 2, {"birdseye-demo: error: --zones must be 1..16"});
  ExpectError(Shell(demo + " --seconds -1"), 2, {"birdseye-demo: error: --seconds must be within (0, 3600]"});
  ExpectError(Shell(demo + " --fps 0"), 2, {"birdseye-demo: error:", "--fps"});
  ExpectError(Shell(demo + " --base-port 80"), 2, {"birdseye-demo: error:", "--base-port", "1024..65533"});
  ExpectError(Shell(demo + " --viewer maybe"), 2, {"birdseye-demo: error:", "--viewer", "'maybe'"});
  ExpectError(Shell(demo + " --log-level loud"), 2, {"birdseye-demo: error: --log-level", "loud"});
  ExpectError(Shell(demo + " --robots many"), 2, {"birdseye-demo: error:", "--robots"});
  EXPECT_FALSE(fs::exists(D("demo_never"))) << "nothing written";
}

// Good options are echoed once at start-up, at info level, naming each.
TEST_F(Cli, CalibEchoesItsOptionsOnce) {
  const Outcome o = Shell(Bin("birdseye-calib") + " zone --camera " + D("truth/camera.yaml") + " --field " + D("field.yaml") +
                          " --image " + D("floor.png") + " --out " + D("echo_zone.yaml") + " --inlier-px 1.5");
  ASSERT_EQ(o.status, 0) << o.output;
  const std::string echo = "birdseye-calib zone: camera=" + D("truth/camera.yaml");
  const size_t at = o.output.find(echo);
  ASSERT_NE(at, std::string::npos) << o.output;
  EXPECT_EQ(o.output.find(echo, at + 1), std::string::npos) << "echoed once";
  EXPECT_NE(o.output.find("inlier-px=1.5 decimate=1"), std::string::npos) << o.output;
  EXPECT_EQ(Shell(Bin("birdseye-calib") + " --log-level warn zone --camera " + D("truth/camera.yaml") + " --field " +
                  D("field.yaml") + " --image " + D("floor.png") + " --out " + D("echo_zone.yaml"))
                .output.find(echo),
            std::string::npos)
      << "not at --log-level warn";
}

}  // namespace
}  // namespace birdseye
