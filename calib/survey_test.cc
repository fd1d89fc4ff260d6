#include "calib/survey.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace birdseye::calib {
namespace {

using geometry::Isometry3;
using Eigen::Vector2d;
using Eigen::Vector3d;

// A row of ceiling cameras over a grid of floor tags, with the true layout and poses kept.
struct Room {
  field::FieldLayout truth;
  std::vector<SurveyCamera> cameras;           // observations filled by Observe
  std::vector<Isometry3> true_polygon_from_camera;
};

geometry::CameraModel Lens(double cx_shift) {
  geometry::CameraModel c;
  c.width = 960;
  c.height = 540;
  c.fx = c.fy = 700;
  c.cx = 479.5 + cx_shift;
  c.cy = 269.5 - cx_shift;
  c.distortion = {-0.08, 0.015, 0.0002, -0.0001, 0.0};
  return c;
}

// Cameras 2 m up along x every 1.6 m (neighbours share about 1.1 m of floor), a tag every 0.4 m.
Room MakeRoom(int cameras, uint32_t seed) {
  Room room;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const double spacing = 1.6;
  int id = 0;
  for (double x = 0.3; x < spacing * (cameras - 1) + 2.0; x += 0.4) {
    for (double y : {0.55, 1.0, 1.45}) {
      field::FloorTag t;
      t.id = id++;
      t.size = 0.12;
      t.x = x + 0.03 * u(rng);
      t.y = y + 0.03 * u(rng);
      t.yaw = 0.5 * u(rng);
      room.truth.floor_tags.push_back(t);
    }
  }
  Eigen::Matrix3d nadir;
  nadir << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  for (int c = 0; c < cameras; ++c) {
    SurveyCamera cam;
    cam.name = "zone" + std::to_string(c + 1);
    cam.camera = Lens(2 * u(rng));
    Isometry3 pose = Isometry3::Identity();
    pose.linear() = Eigen::AngleAxisd(0.04 * u(rng), Vector3d(u(rng), u(rng), 0).normalized()).toRotationMatrix() *
                    Eigen::AngleAxisd(0.3 * u(rng), Vector3d::UnitZ()).toRotationMatrix() * nadir;
    pose.translation() = Vector3d(1.0 + spacing * c + 0.05 * u(rng), 1.0 + 0.05 * u(rng), 2.0 + 0.05 * u(rng));
    room.cameras.push_back(cam);
    room.true_polygon_from_camera.push_back(pose);
  }
  return room;
}

// Every tag fully in view (5 px margin) of each camera, `frames` times, with Gaussian pixel
// noise of sigma_px; normalized corners undistorted from the noisy pixels, as the refiner gives.
void Observe(Room* room, int frames, double sigma_px, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 1);
  for (size_t c = 0; c < room->cameras.size(); ++c) {
    auto& cam = room->cameras[c];
    cam.frames.assign(frames, {});
    const Isometry3 camera_from_polygon = room->true_polygon_from_camera[c].inverse();
    for (int f = 0; f < frames; ++f) {
      for (const auto& t : room->truth.floor_tags) {
        const auto corners = *room->truth.KnownTagCorners(t.id);
        vision::ObservedTag o;
        o.id = t.id;
        bool inside = true;
        for (int k = 0; k < 4 && inside; ++k) {
          const auto p = cam.camera.Project(camera_from_polygon * corners[k]);
          inside = p && p->x() > 5 && p->y() > 5 && p->x() < cam.camera.width - 6 && p->y() < cam.camera.height - 6;
          if (!inside) break;
          o.corners.pixels[k] = *p + sigma_px * Vector2d(noise(rng), noise(rng));
          const auto n = cam.camera.Undistort(o.corners.pixels[k]);
          ASSERT_TRUE(n);
          o.corners.normalized[k] = *n;
        }
        if (inside) cam.frames[f].push_back(o);
      }
    }
  }
}

// The layout as a person starts the survey: only the given tags have a position.
field::FieldLayout HandSurveyed(const field::FieldLayout& truth, const std::vector<int>& surveyed) {
  field::FieldLayout f = truth;
  for (auto& t : f.floor_tags) {
    if (std::find(surveyed.begin(), surveyed.end(), t.id) != surveyed.end()) continue;
    t.surveyed = false;
    t.x = t.y = t.yaw = 0;
  }
  return f;
}

// The highest tag id some camera sees (an anchor no camera sees ties nothing down).
int LastSeen(const Room& room) {
  int last = -1;
  for (const auto& c : room.cameras) {
    for (const auto& f : c.frames) {
      for (const auto& o : f) last = std::max(last, o.id);
    }
  }
  return last;
}

Vector3d Centre(const field::FloorTag& t) { return t.PolygonFromTag().translation(); }

const SurveyedTag& Find(const SurveyResult& r, int id) {
  for (const auto& t : r.tags) {
    if (t.id == id) return t;
  }
  throw std::out_of_range("no tag " + std::to_string(id));
}

TEST(Survey, ExactViewsGiveTheTruth) {
  Room room = MakeRoom(4, 3);
  Observe(&room, 1, 0, 1);
  const int last = LastSeen(room);
  const auto layout = HandSurveyed(room.truth, {0, last});
  std::string why;
  const auto r = SurveyFloor(layout, room.cameras, {}, {}, &why);
  ASSERT_TRUE(r) << why;
  EXPECT_TRUE(r->unconnected.empty());
  EXPECT_EQ(r->anchors, (std::vector<int>{0, last}));
  EXPECT_LT(r->rms_px, 1e-6);
  int solved = 0;
  for (size_t t = 0; t < room.truth.floor_tags.size(); ++t) {
    const auto& truth = room.truth.floor_tags[t];
    const auto& got = r->tags[t];
    if (got.status == TagStatus::kUnsolved) continue;  // out of every camera's view
    ++solved;
    EXPECT_LT((Centre(got.tag) - Centre(truth)).norm(), 1e-6) << "tag " << truth.id;
    EXPECT_LT(std::abs(geometry::WrapAngle(got.tag.yaw - truth.yaw)), 1e-6) << "tag " << truth.id;
    EXPECT_EQ(got.status, truth.id == 0 || truth.id == last ? TagStatus::kAnchor : TagStatus::kSolved);
    EXPECT_TRUE(r->layout.floor_tags[t].surveyed);
  }
  EXPECT_GT(solved, 30);
  EXPECT_EQ(static_cast<size_t>(solved) + r->never_seen.size(), room.truth.floor_tags.size());
  for (size_t c = 0; c < room.cameras.size(); ++c) {
    ASSERT_TRUE(r->cameras[c].connected);
    EXPECT_LT((r->cameras[c].polygon_from_camera.translation() - room.true_polygon_from_camera[c].translation()).norm(), 1e-6);
    const Eigen::AngleAxisd err(r->cameras[c].polygon_from_camera.linear().transpose() * room.true_polygon_from_camera[c].linear());
    EXPECT_LT(err.angle(), 1e-6);
  }
}

TEST(Survey, NoisyCornersStayWithinTheirSigma) {
  // 0.1 px per corner coordinate is 0.1 * 2 m / 700 px = 0.29 mm on the floor; a tag's centre
  // averages 4 corners (0.14 mm), a camera ties to its neighbours through ~6 shared tags, and the
  // 4-camera chain between the anchors adds a few such links: the solved tags should be well under
  // 1 mm off, and each within a few of its own reported sigma.
  Room room = MakeRoom(4, 5);
  Observe(&room, 3, 0.1, 7);
  const int last = LastSeen(room);
  std::string why;
  const auto r = SurveyFloor(HandSurveyed(room.truth, {0, last}), room.cameras, {}, {}, &why);
  ASSERT_TRUE(r) << why;
  double max_mm = 0, sum_z2 = 0;
  int n = 0;
  for (size_t t = 0; t < room.truth.floor_tags.size(); ++t) {
    const auto& got = r->tags[t];
    if (got.status != TagStatus::kSolved) continue;
    const double err_mm = 1000 * (Centre(got.tag) - Centre(room.truth.floor_tags[t])).head<2>().norm();
    max_mm = std::max(max_mm, err_mm);
    EXPECT_GT(got.tag.sigma_mm, 0.01);
    EXPECT_LT(got.tag.sigma_mm, 1.0);
    EXPECT_LT(err_mm, 4 * got.tag.sigma_mm) << "tag " << got.id;
    sum_z2 += std::pow(err_mm / got.tag.sigma_mm, 2);
    ++n;
  }
  EXPECT_LT(max_mm, 1.0);
  // The sigma means what it says: the radial error over sigma has an RMS near 1 (0.5..1.5).
  const double rms_z = std::sqrt(sum_z2 / n);
  EXPECT_GT(rms_z, 0.4);
  EXPECT_LT(rms_z, 1.6);
  EXPECT_NEAR(r->rms_px, 0.1 * std::sqrt(2.0), 0.05);  // per corner, two coordinates
  for (const auto& c : r->cameras) {
    EXPECT_GT(c.sigma_mm, 0);
    EXPECT_LT(c.sigma_mm, 5);
  }
}

TEST(Survey, AMistypedSurveyedTagIsFlaggedAndMovesNothing) {
  Room room = MakeRoom(3, 11);
  Observe(&room, 1, 0, 1);
  const int last = LastSeen(room);
  const int typo = 10;
  // Non-anchor hand-surveyed tags are compared with the solve.
  auto layout = HandSurveyed(room.truth, {0, 4, typo, last});
  layout.floor_tags[typo].x += 0.03;
  SurveyOptions o;
  o.anchors = {0, last};
  std::string why;
  const auto r = SurveyFloor(layout, room.cameras, {}, o, &why);
  ASSERT_TRUE(r) << why;
  EXPECT_EQ(Find(*r, typo).status, TagStatus::kFlagged);
  EXPECT_NEAR(Find(*r, typo).disagreement_mm, 30, 1e-3);
  EXPECT_EQ(Find(*r, 4).status, TagStatus::kSolved);
  EXPECT_LT(Find(*r, 4).disagreement_mm, 1e-3);
  for (size_t t = 0; t < room.truth.floor_tags.size(); ++t) {
    if (r->tags[t].status == TagStatus::kUnsolved) continue;
    EXPECT_LT((Centre(r->tags[t].tag) - Centre(room.truth.floor_tags[t])).norm(), 1e-6) << "tag " << r->tags[t].id;
  }
  // Every surveyed tag an anchor (the default): leaving each out in turn finds the typo, which
  // is dropped from the anchors; the rest of the floor stays on the truth.
  const auto d = SurveyFloor(layout, room.cameras, {}, {}, &why);
  ASSERT_TRUE(d) << why;
  EXPECT_EQ(d->anchors, (std::vector<int>{0, 4, last}));
  EXPECT_EQ(Find(*d, typo).status, TagStatus::kFlagged);
  EXPECT_NEAR(Find(*d, typo).disagreement_mm, 30, 1e-3);
  for (int id : {0, 4, last}) {
    EXPECT_EQ(Find(*d, id).status, TagStatus::kAnchor);
    EXPECT_TRUE(Find(*d, id).compared);
    EXPECT_LT(Find(*d, id).disagreement_mm, 1e-3);
  }
  for (size_t t = 0; t < room.truth.floor_tags.size(); ++t) {
    if (d->tags[t].status == TagStatus::kUnsolved) continue;
    EXPECT_LT((Centre(d->tags[t].tag) - Centre(room.truth.floor_tags[t])).norm(), 1e-6) << "tag " << d->tags[t].id;
  }
}

TEST(Survey, AZoneWithNoSharedTagIsReported) {
  Room room = MakeRoom(3, 13);
  // A fourth camera far away over two tags of its own.
  SurveyCamera far = room.cameras[0];
  far.name = "far";
  Isometry3 pose = room.true_polygon_from_camera[0];
  pose.translation() += Vector3d(30, 0, 0);
  for (int k = 0; k < 2; ++k) {
    field::FloorTag t{900 + k, 0.12, 30.8 + 0.4 * k, 0.9, 0.1};
    room.truth.floor_tags.push_back(t);
  }
  room.cameras.push_back(far);
  room.true_polygon_from_camera.push_back(pose);
  Observe(&room, 1, 0, 1);
  ASSERT_FALSE(room.cameras[3].frames[0].empty());
  const int last = room.truth.floor_tags[room.truth.floor_tags.size() - 3].id;
  std::string why;
  const auto r = SurveyFloor(HandSurveyed(room.truth, {0, last}), room.cameras, {}, {}, &why);
  ASSERT_TRUE(r) << why;
  EXPECT_EQ(r->unconnected, std::vector<std::string>{"far"});
  EXPECT_FALSE(r->cameras[3].connected);
  EXPECT_EQ(Find(*r, 900).status, TagStatus::kUnsolved);
  EXPECT_FALSE(r->layout.floor_tags[room.truth.floor_tags.size() - 1].surveyed);
  EXPECT_EQ(Find(*r, 900).cameras, std::vector<std::string>{"far"});
  EXPECT_TRUE(r->cameras[0].connected);
}

TEST(Survey, DistancesPullTheTagsApart) {
  Room room = MakeRoom(3, 17);
  Observe(&room, 1, 0.3, 3);
  const int last = LastSeen(room);
  const auto layout = HandSurveyed(room.truth, {0, last});
  // A tape measure between tags 6 and 7 says 2 cm more than the truth, with a tiny sigma: the
  // solve meets it (the views alone cannot hold it against so tight a tape).
  const double truth = (Centre(room.truth.floor_tags[6]) - Centre(room.truth.floor_tags[7])).norm();
  std::string why;
  const auto r = SurveyFloor(layout, room.cameras, {{6, 7, truth + 0.02, 1e-6}}, {}, &why);
  ASSERT_TRUE(r) << why;
  const double solved = (Centre(Find(*r, 6).tag) - Centre(Find(*r, 7).tag)).norm();
  EXPECT_NEAR(solved, truth + 0.02, 1e-3);
  // A loose tape (1 m sigma) leaves the views in charge.
  const auto loose = SurveyFloor(layout, room.cameras, {{6, 7, truth + 0.02, 1.0}}, {}, &why);
  ASSERT_TRUE(loose) << why;
  EXPECT_NEAR((Centre(Find(*loose, 6).tag) - Centre(Find(*loose, 7).tag)).norm(), truth, 1e-3);
}

TEST(Survey, BadInputsAreRefusedNamingWhy) {
  Room room = MakeRoom(2, 19);
  Observe(&room, 1, 0, 1);
  std::string why;
  EXPECT_FALSE(SurveyFloor(HandSurveyed(room.truth, {0}), room.cameras, {}, {}, &why));
  EXPECT_NE(why.find("at least 2 anchors"), std::string::npos) << why;
  SurveyOptions o;
  o.anchors = {0, 3};
  EXPECT_FALSE(SurveyFloor(HandSurveyed(room.truth, {0}), room.cameras, {}, o, &why));
  EXPECT_NE(why.find("--anchors: tag 3 is written surveyed: false"), std::string::npos) << why;
  o.anchors = {0, 555};
  EXPECT_FALSE(SurveyFloor(room.truth, room.cameras, {}, o, &why));
  EXPECT_NE(why.find("--anchors: tag 555 is not a floor tag"), std::string::npos) << why;
  EXPECT_FALSE(SurveyFloor(room.truth, room.cameras, {{0, 556, 1.0, 0.001}}, {}, &why));
  EXPECT_NE(why.find("--distances: tag 556"), std::string::npos) << why;
  o = {};
  o.huber_px = 0;
  EXPECT_FALSE(SurveyFloor(room.truth, room.cameras, {}, o, &why));
  EXPECT_NE(why.find("--huber-px"), std::string::npos) << why;
  // Anchors no camera sees.
  auto far = room.truth;
  far.floor_tags.push_back({800, 0.12, 40, 40, 0});
  far.floor_tags.push_back({801, 0.12, 41, 40, 0});
  o = {};
  o.anchors = {800, 801};
  EXPECT_FALSE(SurveyFloor(far, room.cameras, {}, o, &why));
  EXPECT_NE(why.find("no camera sees an anchor"), std::string::npos) << why;
}

}  // namespace
}  // namespace birdseye::calib
