// The evaluation and planning tools as a user runs them. birdseye-eval static and robustness on
// a simulated zone: birdseye-sim renders a zone with three robots standing still, birdseye-node
// detects them into JSON lines, and the tools compare with the simulator's exact positions.
// birdseye-sim sweep feeds birdseye-plan its detection model.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/shell.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;
using birdseye::testing_util::Bin;

using testing_util::Outcome;
using testing_util::Shell;

std::vector<std::vector<std::string>> Csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) c.push_back(cell);
    rows.push_back(c);
  }
  return rows;
}

class Eval : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(testing::TempDir()) / "birdseye_eval";
    fs::remove_all(dir_);
    const auto sim = Shell(Bin("sim", "birdseye-sim") + " zone --out " + dir_.string() +
                           " --frames 1 --views 0 --max-speed 0 --robots 3 --noise 1 --blur 0.5");
    ASSERT_EQ(sim.status, 0) << sim.output;
    const auto node = Shell(Bin("node", "birdseye-node") + " --zone " + D("truth/zone.yaml") + " --field " + D("field.yaml") +
                            " --source 'sim:" + D("scene.yaml") + "?frames=30' --output jsonl:" + D("zone1.jsonl") +
                            " --log-level warn");
    ASSERT_EQ(node.status, 0) << node.output;
    // The surveyed positions: the simulator's exact robot poses (they stand still).
    const auto truth = nlohmann::json::parse(std::ifstream(D("truth/robots.jsonl")));
    std::ofstream pos(D("positions.csv"));
    pos.precision(17);
    pos << "name,tag,x,y,group\n";
    int tag = 100;
    for (const auto& r : truth["robots"]) {
      // r3's surveyed position is written 10 mm off in x: the tool must report that error.
      const double dx = r["robot"] == "r3" ? 0.010 : 0.0;
      pos << r["robot"].get<std::string>() << "," << tag++ << "," << r["x"].get<double>() + dx << "," << r["y"].get<double>() << ","
          << (r["robot"] == "r1" ? "central" : "dispersed") << "\n";
    }
  }
  static std::string D(const std::string& name) { return (dir_ / name).string(); }
  static fs::path dir_;
};
fs::path Eval::dir_;

TEST_F(Eval, StaticReportsSubMillimetreErrorsAndTheInjectedTenMillimetres) {
  const auto r = Shell(Bin("eval", "birdseye-eval") + " static --positions " + D("positions.csv") + " --input zone1=" +
                       D("zone1.jsonl") + " --samples 20 --out " + D("static"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rows = Csv(D("static/static.csv"));
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& row : rows) {
    // position,tag,group,samples,real_x,mean_x,std_x,real_y,mean_y,std_y,error_x,error_y,error
    EXPECT_EQ(std::stoi(row[3]), 20) << row[0];
    EXPECT_LT(std::stod(row[6]), 0.0005) << row[0] << " std x";
    EXPECT_LT(std::stod(row[9]), 0.0005) << row[0] << " std y";
    EXPECT_LT(std::stod(row[11]), 0.001) << row[0] << " error y";
    if (row[0] == "r3") {
      EXPECT_NEAR(std::stod(row[10]), 0.010, 0.001) << "the injected 10 mm";
    } else {
      EXPECT_LT(std::stod(row[10]), 0.001) << row[0] << " error x";
    }
  }
  EXPECT_NE(r.output.find("| central | 1 |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| zone1 | 3 |"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(D("static/static.png")));
}

TEST_F(Eval, RobustnessStaticMarkersAlwaysSeenRemovedOnesNever) {
  const auto r = Shell(Bin("eval", "birdseye-eval") + " robustness --static " + D("zone1.jsonl") + " --static-tags 100,101,102" +
                       " --removed " + D("zone1.jsonl") + " --removed-tags 103,150 --out " + D("robust"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rows = Csv(D("robust/robustness.csv"));
  ASSERT_EQ(rows.size(), 5u);
  for (const auto& row : rows) {
    // experiment,tag,zone,frames,detected,rate
    EXPECT_EQ(std::stoi(row[3]), 30) << row[1];
    EXPECT_EQ(std::stod(row[5]), row[0] == "static" ? 1.0 : 0.0) << row[0] << " " << row[1];
  }
  EXPECT_NE(r.output.find("| removed | 30 |"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(D("robust/robustness.png")));
}

TEST_F(Eval, BadInputsAreNamed) {
  // The shipped example (comments, then a header) loads.
  auto ex = Shell(Bin("eval", "birdseye-eval") + " static --positions deploy/examples/positions.csv --input " + D("zone1.jsonl"));
  EXPECT_EQ(ex.status, 0) << ex.output;
  EXPECT_NE(ex.output.find("| p3 | 101 |"), std::string::npos) << ex.output;
  std::ofstream(D("absent.csv")) << "a,586,1,1\n";
  ex = Shell(Bin("eval", "birdseye-eval") + " static --positions " + D("absent.csv") + " --input " + D("zone1.jsonl"));
  EXPECT_EQ(ex.status, 1) << "no position had a sample: " << ex.output;
  std::ofstream(D("bad_positions.csv")) << "name,tag,x,y\np1,100,1.0,abc\n";
  auto r = Shell(Bin("eval", "birdseye-eval") + " static --positions " + D("bad_positions.csv") + " --input " + D("zone1.jsonl"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("bad_positions.csv"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("line 2 column y"), std::string::npos) << r.output;
  std::ofstream(D("broken.jsonl")) << "{\"seq\": 1}\n";
  r = Shell(Bin("eval", "birdseye-eval") + " robustness --static " + D("broken.jsonl") + " --static-tags 100");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("broken.jsonl: line 1"), std::string::npos) << r.output;
  r = Shell(Bin("eval", "birdseye-eval") + " selfloc --log " + D("no_such_log"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("no_such_log"), std::string::npos) << r.output;
}

// Every tool validates its options once at start-up: exit 2 and a message naming the option;
// the effective options are echoed once at info, and --log-level warn silences the echo.
TEST_F(Eval, OutOfRangeOptionsAreNamedAndTheEffectiveOptionsEchoed) {
  const std::string eval = Bin("eval", "birdseye-eval"), robot = " --robot r1=" + D("a.tum") + ":" + D("a.tum");
  std::ofstream(D("a.tum")) << "1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {eval + " selfloc" + robot + " --radius -1", "--radius"},
      {eval + " selfloc" + robot + " --max-gap 0", "--max-gap"},
      {eval + " selfloc" + robot + " --view-radius -0.5", "--view-radius"},
      {eval + " static --positions " + D("positions.csv") + " --input " + D("zone1.jsonl") + " --samples -3", "--samples"},
      {eval + " robustness --static " + D("zone1.jsonl") + " --static-tags 100 --visit-gap 0", "--visit-gap"},
      {eval + " lanes --field " + D("field.yaml") + robot + " --turn-curvature -1", "--turn-curvature"},
      {eval + " static --positions x --input y --log-level loud", "log level 'loud'"},
      {Bin("plan", "birdseye-plan") + " --tag 0.001", "--tag"},
      {Bin("plan", "birdseye-plan") + " --min-probability 1.5", "--min-probability"},
      {Bin("plan", "birdseye-plan") + " --camera-height 0.2", "--camera-height"},
      {Bin("sim", "birdseye-sim") + " sweep --frames 0", "--frames"},
      {Bin("sim", "birdseye-sim") + " sweep --blur -1", "--blur"},
      {Bin("sim", "birdseye-sim") + " zone --out " + D("never") + " --hfov 300", "--hfov"},
      {Bin("sim", "birdseye-sim") + " zone --out " + D("never") + " --views -1", "--views"},
  };
  for (const auto& [command, option] : bad) {
    const auto r = Shell(command);
    EXPECT_EQ(r.status, 2) << command << "\n" << r.output;
    EXPECT_NE(r.output.find("error: "), std::string::npos) << command << "\n" << r.output;
    EXPECT_NE(r.output.find(option), std::string::npos) << command << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(D("never"))) << "nothing is written before the options are checked";
  auto r = Shell(eval + " selfloc" + robot + " --radius 0.25");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("birdseye-eval: selfloc log=- robots=1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("radius_m=0.25"), std::string::npos) << r.output;
  r = Shell(eval + " selfloc" + robot + " --log-level warn");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("radius_m="), std::string::npos) << r.output;
  r = Shell(Bin("plan", "birdseye-plan") + " --room 3x2 --log-level info");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("birdseye-plan: room=3x2 camera_height=2.2"), std::string::npos) << r.output;
}

TEST_F(Eval, ASweepsDetectionModelDrivesThePlanner) {
  auto r = Shell(Bin("sim", "birdseye-sim") + " sweep --resolutions 640x360,1280x720 --tags 0.16,0.02 --error-tag 0.16 --frames 2" +
                 " --robots 4 --decimate 1 --out " + D("sweep"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("| 1280x720 |"), std::string::npos) << r.output;
  for (const char* f : {"sweep.md", "sweep_cells.csv", "detection_model.csv", "sweep_detection.png", "sweep_error.png"}) {
    EXPECT_TRUE(fs::exists(D(std::string("sweep/") + f))) << f;
  }
  // 16 cm tags always seen, 2 cm tags at 640x360 (4 px) never.
  for (const auto& row : Csv(D("sweep/sweep_cells.csv"))) {
    // width,height,tag_size_m,trials,detected,occluded,probability,...
    if (row[2] == "0.16") EXPECT_EQ(std::stod(row[6]), 1.0) << row[0];
    if (row[2] == "0.02" && row[0] == "640") EXPECT_EQ(std::stod(row[6]), 0.0);
  }
  r = Shell(Bin("plan", "birdseye-plan") + " --room 6x4 --camera-height 2.2 --hfov 70 --resolution 1280x720 --tag 0.1" +
            " --price 100 --model " + D("sweep/detection_model.csv") + " --out " + D("plan"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("| zone grid (x by y) | 3 x 3 = 9 |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| cost | 900 |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| predicted detection probability, worst point | 1.000 |"), std::string::npos) << r.output;
  EXPECT_EQ(Csv(D("plan/cameras.csv")).size(), 9u);
  EXPECT_TRUE(fs::exists(D("plan/coverage.png")));
  r = Shell(Bin("plan", "birdseye-plan") + " --room 6by4");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--room"), std::string::npos) << r.output;
  r = Shell(Bin("plan", "birdseye-plan") + " --model " + D("positions.csv"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("positions.csv: line"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace birdseye
