#include "viewer/camera_panel.h"

#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include <gtest/gtest.h>

#include "core/vision/tag_detector.h"
#include "sim/renderer.h"
#include "sim/scene.h"

namespace birdseye::viewer {
namespace {

vision::Zone TrueZone(const sim::ZoneScene& scene) {
  vision::Zone z;
  z.name = "zone3";
  z.camera = scene.camera;
  z.polygon_from_camera = scene.polygon_from_camera;
  return z;
}

std::string ZoneText(const vision::Zone& z) {
  const std::string path = testing::TempDir() + "camera_panel_zone.yaml";
  vision::SaveZone(path, z);
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The surveyed floor tags projected through the true zone land on the tags as the renderer drew
// them (found by libapriltag on the rendered frame), and the grid stays inside the image.
TEST(ProjectFloor, SurveyedTagsLandOnTheirRenderedPixels) {
  sim::ZoneSceneOptions o;
  o.render.supersample = 2;
  const auto scene = sim::MakeZoneScene(o);
  const sim::ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, o.render);
  const cv::Mat frame = renderer.Render({}, 0);
  const auto detections = vision::TagDetector().Detect(frame);
  const FloorOverlay overlay = ProjectFloor(TrueZone(scene), scene.layout);
  ASSERT_GE(overlay.tags.size(), 4u);
  int matched = 0;
  for (const auto& t : overlay.tags) {
    for (const auto& d : detections) {
      if (d.id != t.id) continue;
      for (int i = 0; i < 4; ++i) EXPECT_LT((d.corners[i] - t.corners[i]).norm(), 0.5) << "tag " << t.id << " corner " << i;
      ++matched;
    }
  }
  EXPECT_EQ(matched, static_cast<int>(overlay.tags.size()));
  ASSERT_GE(overlay.grid.size(), 4u);
  for (const auto& run : overlay.grid) {
    for (const auto& p : run) {
      EXPECT_GE(p.x(), -0.5);
      EXPECT_LE(p.x(), scene.camera.width - 0.5);
      EXPECT_GE(p.y(), -0.5);
      EXPECT_LE(p.y(), scene.camera.height - 0.5);
    }
  }
  // A grid point through the camera lands where the floor point is: the polygon origin's
  // neighbour (0.5, 0.5) m, if in view, is on some run (grid lines cross there).
  const auto cross = scene.camera.Project(scene.polygon_from_camera.inverse() * Eigen::Vector3d(
      std::round(scene.polygon_from_camera.translation().x() * 2) / 2, std::round(scene.polygon_from_camera.translation().y() * 2) / 2, 0));
  ASSERT_TRUE(cross);
  double nearest = 1e9;
  for (const auto& run : overlay.grid) {
    for (const auto& p : run) nearest = std::min(nearest, (p - *cross).norm());
  }
  EXPECT_LT(nearest, 1e-6);
}

// A made-up node: previews from a queue, a zone text (or a failure). The model calls its link
// factory on the UI thread and on the zone fetch's worker threads at once: every use locks.
struct FakeNode {
  std::mutex mutex;
  std::vector<PanelFrame> previews;
  std::optional<std::string> zone_yaml;
  std::string zone_why = "tcp://pi:5560: no reply within 5 s";
  int links = 0;
};

class FakeLink : public CameraLink {
 public:
  explicit FakeLink(FakeNode* node) : node_(node) {}
  std::optional<PanelFrame> Poll(std::string*) override {
    std::lock_guard<std::mutex> lock(node_->mutex);
    if (node_->previews.empty()) return std::nullopt;
    PanelFrame f = node_->previews.front();
    node_->previews.erase(node_->previews.begin());
    return f;
  }
  std::optional<std::string> ZoneYaml(std::string* why) override {
    std::lock_guard<std::mutex> lock(node_->mutex);
    if (!node_->zone_yaml) *why = node_->zone_why;
    return node_->zone_yaml;
  }

 private:
  FakeNode* node_;
};

PanelFrame Preview(uint64_t seq) {
  PanelFrame f;
  f.preview.node_id = "zone3";
  f.preview.seq = seq;
  f.preview.image_width = 1280;
  f.preview.image_height = 720;
  f.preview.tags.push_back({7, {1, 2, 3, 4, 5, 6, 7, 8}, false});
  f.image = cv::Mat(360, 640, CV_8UC1, cv::Scalar(128));
  return f;
}

// Polls until the zone fetch (a worker thread) has finished.
void PollUntilZone(CameraPanelModel* m) {
  for (int i = 0; i < 2500 && m->fetching_zone(); ++i) {
    m->Poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  m->Poll();
}

TEST(CameraPanelModel, ShowsTheNewestPreviewAndTheZoneOverlay) {
  const auto scene = sim::MakeZoneScene({});
  FakeNode node;
  node.zone_yaml = ZoneText(TrueZone(scene));
  CameraPanelModel m({"tcp://pi:5560"}, scene.layout, [&](const std::string&) {
    std::lock_guard<std::mutex> lock(node.mutex);
    ++node.links;
    return std::make_unique<FakeLink>(&node);
  });
  EXPECT_EQ(m.selected(), "tcp://pi:5560");
  EXPECT_FALSE(m.Poll());
  EXPECT_NE(m.status().find("waiting for a preview from tcp://pi:5560"), std::string::npos) << m.status();
  node.previews = {Preview(5)};
  EXPECT_TRUE(m.Poll());
  ASSERT_TRUE(m.frame());
  EXPECT_EQ(m.frame()->preview.seq, 5u);
  PollUntilZone(&m);
  ASSERT_TRUE(m.zone());
  ASSERT_TRUE(m.overlay());
  EXPECT_EQ(m.overlay()->tags.size(), ProjectFloor(TrueZone(scene), scene.layout).tags.size());
  EXPECT_NE(m.status().find("zone zone3"), std::string::npos) << m.status();
  EXPECT_EQ(node.links, 2);  // the UI's and the zone fetcher's
}

TEST(CameraPanelModel, ACameraOnlyNodeAndAFailedFetchAreSaid) {
  const auto scene = sim::MakeZoneScene({});
  FakeNode node;
  node.previews = {Preview(1)};
  CameraPanelModel m({"tcp://pi:5560"}, scene.layout, [&](const std::string&) { return std::make_unique<FakeLink>(&node); });
  PollUntilZone(&m);
  EXPECT_FALSE(m.zone());
  EXPECT_NE(m.status().find("zone: tcp://pi:5560: no reply"), std::string::npos) << m.status();
  node.zone_yaml = "";
  m.RefetchZone();
  PollUntilZone(&m);
  EXPECT_NE(m.status().find("camera-only"), std::string::npos) << m.status();
  node.zone_yaml = "camera: [1, 2";
  m.RefetchZone();
  PollUntilZone(&m);
  EXPECT_FALSE(m.overlay());
  EXPECT_NE(m.status().find("tcp://pi:5560 zone: malformed YAML"), std::string::npos) << m.status();
}

TEST(CameraPanelModel, NodesHeardOnTheFeedAreOffered) {
  const auto scene = sim::MakeZoneScene({});
  FakeNode node;
  std::vector<std::string> opened;
  CameraPanelModel m({}, scene.layout, [&](const std::string& e) {
    std::lock_guard<std::mutex> lock(node.mutex);
    opened.push_back(e);
    return std::make_unique<FakeLink>(&node);
  });
  EXPECT_FALSE(m.active());
  std::map<std::string, messages::NodeStatus> statuses;
  statuses["zone1"].node_id = "zone1";  // without --serve
  statuses["zone3"].serve_endpoint = "tcp://pi-zone3:5560";
  statuses["zone4"].serve_endpoint = "tcp://pi-zone4:5560";
  m.AddDiscovered(statuses);
  EXPECT_TRUE(m.active());
  EXPECT_EQ(m.endpoints(), (std::vector<std::string>{"tcp://pi-zone3:5560", "tcp://pi-zone4:5560"}));
  EXPECT_EQ(m.selected(), "tcp://pi-zone3:5560");
  node.previews = {Preview(9)};
  m.Poll();
  m.Select("tcp://pi-zone4:5560");
  EXPECT_FALSE(m.frame());  // another node's preview is not shown as this one's
  m.Select("tcp://typed:5560");
  EXPECT_EQ(m.endpoints().size(), 3u);
  EXPECT_EQ(m.selected(), "tcp://typed:5560");
}

}  // namespace
}  // namespace birdseye::viewer
