#include "core/wire/schemas.h"

#include <memory>
#include <set>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/dynamic_message.h>
#include <gtest/gtest.h>

#include "core/wire/foxglove.h"
#include "core/wire/wire.h"

namespace birdseye::wire {
namespace {

TEST(Schemas, EveryIdRoundTripsThroughItsName) {
  const std::pair<const char*, SchemaId> names[] = {
      {"ZoneFrame", SchemaId::kZoneFrame},     {"NodeStatus", SchemaId::kNodeStatus},         {"WorldState", SchemaId::kWorldState},
      {"Event", SchemaId::kEvent},             {"Belief", SchemaId::kBelief},                 {"Ping", SchemaId::kPing},
      {"PoseInFrame", SchemaId::kPoseInFrame}, {"FrameTransform", SchemaId::kFrameTransform}, {"SceneUpdate", SchemaId::kSceneUpdate}};
  ASSERT_EQ(std::size(names), kAllSchemaIds.size());
  for (const auto& [name, id] : names) {
    EXPECT_EQ(ToString(id), name);
    EXPECT_EQ(SchemaIdFromString(name), id) << name;
  }
  for (const SchemaId id : kAllSchemaIds) EXPECT_EQ(SchemaIdFromString(ToString(id)), id);
  for (const char* bad : {"", "Nope", "worldstate", "birdseye.v1.WorldState", "WorldState "}) EXPECT_FALSE(SchemaIdFromString(bad)) << bad;
}

TEST(Schemas, FullNamesAndEncoding) {
  EXPECT_EQ(SchemaFor(SchemaId::kWorldState).name, "birdseye.v1.WorldState");
  EXPECT_EQ(SchemaFor(SchemaId::kZoneFrame).name, "birdseye.v1.ZoneFrame");
  EXPECT_EQ(SchemaFor(SchemaId::kBelief).name, "birdseye.v1.Belief");
  EXPECT_EQ(SchemaFor(SchemaId::kPoseInFrame).name, "foxglove.PoseInFrame");
  EXPECT_EQ(SchemaFor(SchemaId::kFrameTransform).name, "foxglove.FrameTransform");
  EXPECT_EQ(SchemaFor(SchemaId::kSceneUpdate).name, "foxglove.SceneUpdate");
  for (const SchemaId id : kAllSchemaIds) EXPECT_EQ(SchemaFor(id).encoding, "protobuf") << ToString(id);
}

// A reader with nothing but the schema record: the files of the set, in order, build a pool (so
// every dependency comes before its user), and the pool knows the message by its full name.
struct SchemaReader {
  google::protobuf::DescriptorPool pool;
  google::protobuf::DynamicMessageFactory factory{&pool};
  const google::protobuf::Descriptor* type = nullptr;

  explicit SchemaReader(const Schema& s) {
    google::protobuf::FileDescriptorSet set;
    if (!set.ParseFromString(s.data)) {
      ADD_FAILURE() << s.name << ": data is not a FileDescriptorSet";
      return;
    }
    std::set<std::string> files;
    for (const auto& f : set.file()) {
      EXPECT_TRUE(files.insert(f.name()).second) << s.name << ": " << f.name() << " twice";
      if (!pool.BuildFile(f)) {
        ADD_FAILURE() << s.name << ": " << f.name() << " does not build (a dependency missing or after it)";
        return;
      }
    }
    type = pool.FindMessageTypeByName(s.name);
    EXPECT_TRUE(type) << s.name << " is not in its own schema";
  }
  std::unique_ptr<google::protobuf::Message> Parse(const std::string& bytes) {
    std::unique_ptr<google::protobuf::Message> m(factory.GetPrototype(type)->New());
    EXPECT_TRUE(m->ParseFromString(bytes));
    return m;
  }
};

TEST(Schemas, EverySchemaIsSelfContained) {
  for (const SchemaId id : kAllSchemaIds) {
    SchemaReader reader(SchemaFor(id));
    EXPECT_TRUE(reader.type) << ToString(id);
  }
  // PoseInFrame needs google/protobuf/timestamp.proto and foxglove/geometry.proto inside.
  google::protobuf::FileDescriptorSet set;
  ASSERT_TRUE(set.ParseFromString(SchemaFor(SchemaId::kPoseInFrame).data));
  std::set<std::string> files;
  for (const auto& f : set.file()) files.insert(f.name());
  EXPECT_EQ(files, (std::set<std::string>{"google/protobuf/timestamp.proto", "foxglove/geometry.proto", "foxglove/PoseInFrame.proto"}));
}

// What a generic reader (Foxglove, mcap cat) sees through the embedded schema alone.
TEST(Schemas, MessagesDecodeThroughTheirEmbeddedSchema) {
  SchemaReader world(SchemaFor(SchemaId::kWorldState));
  ASSERT_TRUE(world.type);
  messages::WorldState w;
  w.t_ns = 5'000'000'123;
  w.seq = 9;
  messages::Track t;
  t.robot = "r2";
  t.x = 1.5;
  t.yaw = -0.25;
  t.state = messages::TrackState::kConfirmed;
  w.tracks = {t};
  const auto m = world.Parse(Encode(w));
  const auto* d = m->GetDescriptor();
  const auto* r = m->GetReflection();
  EXPECT_EQ(r->GetInt64(*m, d->FindFieldByName("t_ns")), 5'000'000'123);
  EXPECT_EQ(r->GetUInt64(*m, d->FindFieldByName("seq")), 9u);
  ASSERT_EQ(r->FieldSize(*m, d->FindFieldByName("tracks")), 1);
  const auto& track = r->GetRepeatedMessage(*m, d->FindFieldByName("tracks"), 0);
  const auto* td = track.GetDescriptor();
  EXPECT_EQ(track.GetReflection()->GetString(track, td->FindFieldByName("robot")), "r2");
  EXPECT_EQ(track.GetReflection()->GetDouble(track, td->FindFieldByName("x")), 1.5);
  EXPECT_EQ(track.GetReflection()->GetDouble(track, td->FindFieldByName("yaw")), -0.25);
  EXPECT_EQ(track.GetReflection()->GetEnum(track, td->FindFieldByName("state"))->name(), "TRACK_STATE_CONFIRMED");

  SchemaReader event(SchemaFor(SchemaId::kEvent));
  ASSERT_TRUE(event.type);
  const auto e = event.Parse(Encode(messages::Event{7, messages::EventKind::kLineCross, "r1", "crossed finish", "finish", 1}));
  EXPECT_EQ(e->GetReflection()->GetString(*e, e->GetDescriptor()->FindFieldByName("kind")), "line_cross");

  SchemaReader pose(SchemaFor(SchemaId::kPoseInFrame));
  ASSERT_TRUE(pose.type);
  const auto p = pose.Parse(EncodePoseInFrame(t, 1'000'000'007));
  EXPECT_EQ(p->GetReflection()->GetString(*p, p->GetDescriptor()->FindFieldByName("frame_id")), "polygon");
}

}  // namespace
}  // namespace birdseye::wire
