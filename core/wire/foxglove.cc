#include "core/wire/foxglove.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "proto/foxglove/FrameTransform.pb.h"
#include "proto/foxglove/PoseInFrame.pb.h"
#include "proto/foxglove/SceneUpdate.pb.h"

namespace birdseye::wire {

namespace {
// Seconds rounded down, so that nanos stays in [0, 1e9) as google.protobuf.Timestamp requires,
// also before 1970.
void SetTime(int64_t t_ns, google::protobuf::Timestamp* ts) {
  int64_t seconds = t_ns / 1'000'000'000, nanos = t_ns % 1'000'000'000;
  if (nanos < 0) {
    seconds -= 1;
    nanos += 1'000'000'000;
  }
  ts->set_seconds(seconds);
  ts->set_nanos(static_cast<int32_t>(nanos));
}
// The rotation by yaw about +z.
void SetYaw(double yaw, foxglove::Quaternion* q) {
  q->set_x(0);
  q->set_y(0);
  q->set_z(std::sin(yaw / 2));
  q->set_w(std::cos(yaw / 2));
}
}  // namespace

std::string EncodePoseInFrame(const messages::Track& t, int64_t t_ns) {
  foxglove::PoseInFrame p;
  SetTime(t_ns, p.mutable_timestamp());
  p.set_frame_id(kFoxgloveFrame);
  p.mutable_pose()->mutable_position()->set_x(t.x);
  p.mutable_pose()->mutable_position()->set_y(t.y);
  SetYaw(t.yaw, p.mutable_pose()->mutable_orientation());
  return p.SerializeAsString();
}

std::string EncodeFrameTransform(const messages::Track& t, int64_t t_ns) {
  foxglove::FrameTransform p;
  SetTime(t_ns, p.mutable_timestamp());
  p.set_parent_frame_id(kFoxgloveFrame);
  p.set_child_frame_id(t.robot);
  p.mutable_translation()->set_x(t.x);
  p.mutable_translation()->set_y(t.y);
  SetYaw(t.yaw, p.mutable_rotation());
  return p.SerializeAsString();
}

std::string EncodeSceneUpdate(const field::FieldLayout& layout, const messages::WorldState& state) {
  foxglove::SceneUpdate u;
  auto* map = u.add_entities();
  SetTime(state.t_ns, map->mutable_timestamp());
  map->set_frame_id(kFoxgloveFrame);
  map->set_id("map");
  if (layout.width > 0 && layout.length > 0) {
    auto* outline = map->add_lines();
    outline->set_type(foxglove::LinePrimitive::LINE_LOOP);
    outline->set_thickness(0.01);
    outline->mutable_pose()->mutable_orientation()->set_w(1);
    for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0, 0}, {layout.width, 0}, {layout.width, layout.length}, {0, layout.length}}) {
      auto* p = outline->add_points();
      p->set_x(x);
      p->set_y(y);
    }
    outline->mutable_color()->set_r(0.6);
    outline->mutable_color()->set_g(0.6);
    outline->mutable_color()->set_b(0.6);
    outline->mutable_color()->set_a(1);
  }
  for (const auto& t : layout.floor_tags) {
    auto* cube = map->add_cubes();
    const auto pose = t.PolygonFromTag();
    cube->mutable_pose()->mutable_position()->set_x(pose.translation().x());
    cube->mutable_pose()->mutable_position()->set_y(pose.translation().y());
    cube->mutable_pose()->mutable_position()->set_z(0.001);
    SetYaw(t.yaw, cube->mutable_pose()->mutable_orientation());
    cube->mutable_size()->set_x(t.size);
    cube->mutable_size()->set_y(t.size);
    cube->mutable_size()->set_z(0.002);
    cube->mutable_color()->set_a(1);
  }
  for (const auto& tr : state.tracks) {
    auto* e = u.add_entities();
    SetTime(state.t_ns, e->mutable_timestamp());
    e->set_frame_id(kFoxgloveFrame);
    e->set_id("robot/" + tr.robot);
    const field::Robot* robot = layout.FindRobot(tr.tag);
    const double radius = robot && robot->radius > 0 ? robot->radius : 0.08;
    const double height = robot ? std::max(robot->height, 0.02) : 0.1;
    auto* c = e->add_cylinders();
    c->mutable_pose()->mutable_position()->set_x(tr.x);
    c->mutable_pose()->mutable_position()->set_y(tr.y);
    c->mutable_pose()->mutable_position()->set_z(height / 2);
    SetYaw(tr.yaw, c->mutable_pose()->mutable_orientation());
    c->mutable_size()->set_x(2 * radius);
    c->mutable_size()->set_y(2 * radius);
    c->mutable_size()->set_z(height);
    c->set_bottom_scale(1);
    c->set_top_scale(1);
    c->mutable_color()->set_r(0.1);
    c->mutable_color()->set_g(0.6);
    c->mutable_color()->set_b(1.0);
    c->mutable_color()->set_a(0.8);
    auto* text = e->add_texts();
    text->mutable_pose()->mutable_position()->set_x(tr.x);
    text->mutable_pose()->mutable_position()->set_y(tr.y);
    text->mutable_pose()->mutable_position()->set_z(height + 0.05);
    text->mutable_pose()->mutable_orientation()->set_w(1);
    text->set_billboard(true);
    text->set_font_size(14);
    text->set_scale_invariant(true);
    text->set_text(tr.robot);
    text->mutable_color()->set_r(1);
    text->mutable_color()->set_g(1);
    text->mutable_color()->set_b(1);
    text->mutable_color()->set_a(1);
  }
  return u.SerializeAsString();
}

}  // namespace birdseye::wire
