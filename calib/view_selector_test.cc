#include "calib/view_selector.h"

#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "sim/scene.h"

namespace birdseye::calib {
namespace {

// The simulator's camera and board poses, and each pose's exact corners (the board's inner
// corners projected through the true camera, no detector in between).
struct Boards {
  sim::ZoneScene scene = sim::MakeZoneScene({});
  sim::BoardSpec board;
  std::vector<geometry::Isometry3> poses = sim::BoardPoses(scene.camera, board, 24, 7);
  cv::Size size{scene.camera.width, scene.camera.height};

  ViewCorners Corners(size_t i, double noise_px = 0, uint32_t seed = 1) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0, noise_px > 0 ? noise_px : 1);
    ViewCorners v;
    for (int r = 0; r < board.rows; ++r) {
      for (int c = 0; c < board.cols; ++c) {
        const Eigen::Vector3d p(c * board.square, r * board.square, 0);
        const auto px = scene.camera.Project(poses[i] * p);
        EXPECT_TRUE(px);
        double du = 0, dv = 0;
        if (noise_px > 0) du = noise(rng), dv = noise(rng);
        v.image.emplace_back(static_cast<float>(px->x() + du), static_cast<float>(px->y() + dv));
        v.object.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.f);
      }
    }
    return v;
  }
};

TEST(ViewSelector, AMovingBoardIsNeverKept) {
  const Boards b;
  ViewSelector s({}, b.size);
  for (size_t i = 0; i < b.poses.size(); ++i) {
    const auto v = s.Feed(b.Corners(i));
    EXPECT_EQ(v.kind, ViewVerdict::Kind::kMoving) << i << ": " << v.reason;
  }
  EXPECT_EQ(s.kept(), 0);
  EXPECT_EQ(s.cells_covered(), 0);
}

TEST(ViewSelector, AStillNewBoardIsKeptOnItsSecondFrame) {
  const Boards b;
  ViewSelector s({}, b.size);
  EXPECT_EQ(s.Feed(b.Corners(0)).kind, ViewVerdict::Kind::kMoving);
  const auto v = s.Feed(b.Corners(0, 0.3, 2));  // noise well under the 1 px of "still"
  EXPECT_TRUE(v.keep()) << v.reason;
  EXPECT_GT(v.new_cells, 0);
  EXPECT_TRUE(v.new_tilt);
  EXPECT_EQ(s.kept(), 1);
}

TEST(ViewSelector, CornersMovingMoreThanStillPxAreMoving) {
  const Boards b;
  ViewSelector s({}, b.size);
  s.Feed(b.Corners(0));
  const auto v = s.Feed(b.Corners(0, 2.0, 3));
  EXPECT_EQ(v.kind, ViewVerdict::Kind::kMoving) << v.reason;
  EXPECT_GT(v.motion_px, 1.0);
  ViewSelectorOptions loose;
  loose.still_px = 5;
  ViewSelector t(loose, b.size);
  t.Feed(b.Corners(0));
  EXPECT_TRUE(t.Feed(b.Corners(0, 2.0, 3)).keep());
}

TEST(ViewSelector, ARepeatIsSkipped) {
  const Boards b;
  ViewSelector s({}, b.size);
  s.Feed(b.Corners(0));
  ASSERT_TRUE(s.Feed(b.Corners(0)).keep());
  EXPECT_EQ(s.Feed(b.Corners(0)).kind, ViewVerdict::Kind::kNothingNew);  // held longer
  s.Feed(std::nullopt);                                                   // taken away
  s.Feed(b.Corners(0));                                                   // and back
  const auto v = s.Feed(b.Corners(0));
  EXPECT_EQ(v.kind, ViewVerdict::Kind::kNothingNew) << v.reason;
  EXPECT_EQ(s.kept(), 1);
}

TEST(ViewSelector, NoBoardAndOtherCornersBreakStillness) {
  const Boards b;
  ViewSelector s({}, b.size);
  s.Feed(b.Corners(0));
  EXPECT_EQ(s.Feed(std::nullopt).kind, ViewVerdict::Kind::kNoBoard);
  EXPECT_EQ(s.Feed(b.Corners(0)).kind, ViewVerdict::Kind::kMoving);  // no previous frame to agree with
  ViewCorners partial = b.Corners(0);                                 // a ChArUco board partly hidden
  partial.image.pop_back();
  partial.object.pop_back();
  EXPECT_EQ(s.Feed(partial).kind, ViewVerdict::Kind::kMoving);
  EXPECT_EQ(s.kept(), 0);
}

TEST(ViewSelector, CoverageGrowsWithTheCellsOfTheKeptViews) {
  const Boards b;
  ViewSelectorOptions o;
  o.count = 1000;
  ViewSelector s(o, b.size);
  std::set<int> truth;  // cells of the 8 x 6 grid holding a corner of a kept view
  int previous = 0;
  for (size_t i = 0; i < b.poses.size(); ++i) {
    s.Feed(b.Corners(i));
    const auto v = s.Feed(b.Corners(i));
    if (v.keep()) {
      for (const auto& p : b.Corners(i).image) truth.insert(static_cast<int>(p.y / (b.size.height / 6.0)) * 8 + static_cast<int>(p.x / (b.size.width / 8.0)));
      EXPECT_EQ(s.cells_covered(), previous + v.new_cells);
    } else {
      EXPECT_EQ(v.kind, ViewVerdict::Kind::kNothingNew);
      EXPECT_EQ(v.new_cells, 0);
    }
    previous = s.cells_covered();
    EXPECT_EQ(s.cells_covered(), static_cast<int>(truth.size()));
  }
  EXPECT_GE(s.kept(), 8);
  EXPECT_GE(s.cells_covered(), 40);
  const std::string text = s.CoverageText();
  EXPECT_EQ(static_cast<int>(std::count(text.begin(), text.end(), '#')), s.cells_covered());
  EXPECT_EQ(static_cast<int>(std::count(text.begin(), text.end(), '.')), 48 - s.cells_covered()) << text;
}

TEST(ViewSelector, DoneAtCount) {
  const Boards b;
  ViewSelectorOptions o;
  o.count = 3;
  ViewSelector s(o, b.size);
  size_t i = 0;
  while (!s.done() && i < b.poses.size()) {
    s.Feed(b.Corners(i));
    s.Feed(b.Corners(i));
    ++i;
  }
  EXPECT_EQ(s.kept(), 3);
  s.Feed(b.Corners(i));
  EXPECT_EQ(s.Feed(b.Corners(i)).kind, ViewVerdict::Kind::kDone);
  EXPECT_EQ(s.kept(), 3);
}

TEST(ViewSelector, DoneAtFullCoverageBeforeCount) {
  const Boards b;
  ViewSelectorOptions o;
  o.grid_cols = 2;
  o.grid_rows = 2;
  o.count = 1000;
  ViewSelector s(o, b.size);
  for (size_t i = 0; i < b.poses.size() && !s.done(); ++i) {
    s.Feed(b.Corners(i));
    s.Feed(b.Corners(i));
  }
  EXPECT_TRUE(s.full_coverage());
  EXPECT_TRUE(s.done());
  EXPECT_EQ(s.cells_covered(), 4);
  EXPECT_LT(s.kept(), 24);
}

// The tilt from the corners is the board's true tilt: exactly (0.05 degrees) through a lens
// without distortion, square pixels and a centred principal point; within 8 degrees through the
// simulator's wide lens (k1 -0.11, fx/fy 1.0015, principal point 4.7 px off centre).
void ExpectTiltsMatch(bool distortion, double tolerance_deg) {
  Boards b;
  if (!distortion) {  // and square pixels and the principal point at the centre, as the estimate assumes
    b.scene.camera.distortion.clear();
    b.scene.camera.fy = b.scene.camera.fx;
    b.scene.camera.cx = b.size.width / 2.0 - 0.5;
    b.scene.camera.cy = b.size.height / 2.0 - 0.5;
  }
  b.poses = sim::BoardPoses(b.scene.camera, b.board, 60, 11);
  const ViewSelectorOptions o;
  std::set<int> bins;
  for (size_t i = 0; i < b.poses.size(); ++i) {
    Eigen::Vector3d n = b.poses[i].linear().col(2);
    if (n.z() < 0) n = -n;
    BoardTilt truth;
    truth.tilt_deg = std::acos(n.z()) * 180 / M_PI;
    truth.direction_deg = std::atan2(n.y(), n.x()) * 180 / M_PI;
    const auto t = EstimateTilt(b.Corners(i), b.size, o);
    ASSERT_TRUE(t) << i;
    EXPECT_NEAR(t->tilt_deg, truth.tilt_deg, tolerance_deg) << "pose " << i;
    // The direction is undefined for a board facing the camera; at 10 degrees it is firm.
    EXPECT_NEAR(std::remainder(t->direction_deg - truth.direction_deg, 360.0), 0, 3 * tolerance_deg) << "pose " << i;
    if (!distortion) {
      EXPECT_EQ(TiltBin(b.Corners(i), b.size, o), TiltBin(truth, o)) << "pose " << i;
    }
    bins.insert(TiltBin(truth, o));
  }
  EXPECT_GE(bins.size(), 6u);
}

TEST(EstimateTilt, IsTheTrueTiltWithoutDistortion) { ExpectTiltsMatch(false, 0.05); }

TEST(EstimateTilt, IsNearTheTrueTiltThroughAWideLens) { ExpectTiltsMatch(true, 8); }

TEST(TiltBin, BinsByAngleAndDirection) {
  const ViewSelectorOptions o;
  EXPECT_EQ(TiltBin(BoardTilt{5, 90}, o), 0);
  EXPECT_EQ(TiltBin(BoardTilt{20, 0}, o), 1);
  EXPECT_EQ(TiltBin(BoardTilt{20, 90}, o), 2);
  EXPECT_EQ(TiltBin(BoardTilt{20, 180}, o), 3);
  EXPECT_EQ(TiltBin(BoardTilt{20, -90}, o), 4);
  EXPECT_EQ(TiltBin(BoardTilt{35, -170}, o), 7);
  EXPECT_EQ(TiltBinName(7), "steep-left");
}

TEST(ParseCellGrid, ColsByRows) {
  int c = 0, r = 0;
  std::string why;
  ASSERT_TRUE(ParseCellGrid("8x6", &c, &r, &why));
  EXPECT_EQ(c, 8);
  EXPECT_EQ(r, 6);
  EXPECT_FALSE(ParseCellGrid("8-6", &c, &r, &why));
  EXPECT_NE(why.find("--cell-grid"), std::string::npos);
  ViewSelectorOptions o;
  o.grid_cols = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--cell-grid"), std::string::npos);
}

}  // namespace
}  // namespace birdseye::calib
