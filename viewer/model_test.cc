#include "viewer/model.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "viewer/map_view.h"

namespace birdseye::viewer {
namespace {

TEST(MapView, FitZoomAndPanKeepPointsWhereTheyBelong) {
  const MapView v = MapView::Fit(4.0, 2.0, 0, 0, 1000, 600, 50);
  EXPECT_DOUBLE_EQ(v.px_per_m, 225.0);  // min((1000-100)/4, (600-100)/2)
  const auto origin = v.ScreenFromPolygon(0, 0), corner = v.ScreenFromPolygon(4, 2);
  EXPECT_DOUBLE_EQ(origin.x(), 50);
  EXPECT_DOUBLE_EQ(corner.x(), 950);
  EXPECT_DOUBLE_EQ(origin.y() - corner.y(), 450);  // y up on the floor, down on the screen
  EXPECT_DOUBLE_EQ((origin.y() + corner.y()) / 2, 300);
  MapView z = v;
  const auto before = z.PolygonFromScreen(400, 200);
  z.ZoomAt(400, 200, 2.0);
  const auto after = z.PolygonFromScreen(400, 200);
  EXPECT_NEAR((before - after).norm(), 0, 1e-12);
  EXPECT_DOUBLE_EQ(z.px_per_m, 450.0);
  z.CentreOn(1, 1, 500, 300);
  EXPECT_NEAR((z.ScreenFromPolygon(1, 1) - Eigen::Vector2d(500, 300)).norm(), 0, 1e-9);
}

TEST(ZoneFootprint, NadirPinholeSeesTheExpectedRectangle) {
  vision::Zone z;
  z.name = "z";
  z.camera.width = 640;
  z.camera.height = 480;
  z.camera.fx = z.camera.fy = 320;
  z.camera.cx = 319.5;
  z.camera.cy = 239.5;
  Eigen::Matrix3d nadir;
  nadir << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  z.polygon_from_camera.linear() = nadir;
  z.polygon_from_camera.translation() = Eigen::Vector3d(2, 1, 2);
  const auto poly = ZoneFootprint(z, 4);
  ASSERT_EQ(poly.size(), 16u);
  double minx = 1e9, maxx = -1e9, miny = 1e9, maxy = -1e9, area = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    minx = std::min(minx, poly[i].x());
    maxx = std::max(maxx, poly[i].x());
    miny = std::min(miny, poly[i].y());
    maxy = std::max(maxy, poly[i].y());
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  // Half-width 319.5 px / 320 px * 2 m.
  EXPECT_NEAR(minx, 2 - 2 * 319.5 / 320, 1e-9);
  EXPECT_NEAR(maxx, 2 + 2 * 319.5 / 320, 1e-9);
  EXPECT_NEAR(maxy - miny, 2 * 2 * 239.5 / 320, 1e-9);
  EXPECT_GT(area, 0) << "counter-clockwise seen from above";
}

TEST(Model, TrailsAreBoundedAndFiguresAccumulate) {
  field::FieldLayout f;
  f.robots.push_back({"r1", 100, 0.1, 0.1, 0, 0.09});
  Model m(f, 1.0);
  for (int i = 0; i <= 30; ++i) {
    messages::WorldState w;
    w.t_ns = i * 100'000'000ll;
    messages::Track t;
    t.robot = "r1";
    t.x = 0.05 * i;
    t.state = messages::TrackState::kConfirmed;
    w.tracks = {t};
    m.Feed(w);
  }
  const auto& trail = m.trails().at("r1");
  EXPECT_EQ(trail.size(), 11u);  // the last 1 s at 10 Hz
  EXPECT_NEAR(m.distance_m("r1"), 1.5, 1e-9);
  EXPECT_NEAR(m.average_speed("r1"), 0.5, 1e-9);
  m.Reset();
  EXPECT_TRUE(m.trails().empty());
}

TEST(Model, TimeInLaneCountsOnlyTheTimeInsideTheLaneWidth) {
  field::FieldLayout f;
  f.robots.push_back({"r1", 100, 0.1, 0.1, 0, 0.09});
  f.lanes.push_back({"straight", 0.2, {{0, 1}, {10, 1}}});
  Model m(f, 10);
  // 2 s at 10 Hz: the first second on the lane centre, the second 0.5 m beside it.
  for (int i = 0; i <= 20; ++i) {
    messages::WorldState w;
    w.t_ns = i * 100'000'000ll;
    messages::Track t;
    t.robot = "r1";
    t.x = 0.1 * i;
    t.y = i <= 10 ? 1.0 : 1.5;
    t.state = messages::TrackState::kConfirmed;
    w.tracks = {t};
    m.Feed(w);
  }
  EXPECT_NEAR(m.time_in_lane("r1"), 0.5, 1e-9);
  EXPECT_NEAR(DistanceToPolyline({5, 1.3}, f.lanes[0].centre), 0.3, 1e-12);
  EXPECT_NEAR(DistanceToPolyline({-3, 5}, f.lanes[0].centre), 5.0, 1e-12);
}

}  // namespace
}  // namespace birdseye::viewer

namespace birdseye::viewer {
namespace {

TEST(Model, TheNewestBeliefPerRobotIsShownWhileFresh) {
  field::FieldLayout f;
  f.robots.push_back({"r1", 100, 0.1, 0.1, 0, 0.1});
  Model m(f);
  messages::WorldState w;
  w.t_ns = 10'000'000'000;
  m.Feed(w);
  messages::Belief b;
  b.robot = "r1";
  b.has_pose = true;
  b.t_ns = 9'800'000'000;
  b.x = 1;
  m.AddBelief(b);
  messages::Belief older = b;
  older.t_ns = 9'700'000'000;
  older.x = 2;
  m.AddBelief(older);  // arrives late: ignored
  auto shown = m.CurrentBeliefs();
  ASSERT_EQ(shown.size(), 1u);
  EXPECT_EQ(shown[0].x, 1);
  w.t_ns = 10'400'000'000;  // 0.6 s after the belief: stale
  m.Feed(w);
  EXPECT_TRUE(m.CurrentBeliefs().empty());
  m.Reset();
  EXPECT_TRUE(m.CurrentBeliefs(1e9).empty());
}

}  // namespace
}  // namespace birdseye::viewer
