#include "core/wire/schemas.h"

#include <cstdlib>
#include <functional>
#include <set>

#include <google/protobuf/descriptor.pb.h>

#include "proto/birdseye.pb.h"
#include "proto/foxglove/FrameTransform.pb.h"
#include "proto/foxglove/PoseInFrame.pb.h"
#include "proto/foxglove/SceneUpdate.pb.h"

namespace birdseye::wire {

static_assert(static_cast<size_t>(SchemaId::kSceneUpdate) + 1 == kAllSchemaIds.size(), "kAllSchemaIds must list every SchemaId");

namespace {

const google::protobuf::Descriptor* DescriptorOf(SchemaId id) {
  switch (id) {
    case SchemaId::kZoneFrame: return birdseye::v1::ZoneFrame::descriptor();
    case SchemaId::kNodeStatus: return birdseye::v1::NodeStatus::descriptor();
    case SchemaId::kWorldState: return birdseye::v1::WorldState::descriptor();
    case SchemaId::kEvent: return birdseye::v1::Event::descriptor();
    case SchemaId::kBelief: return birdseye::v1::Belief::descriptor();
    case SchemaId::kPing: return birdseye::v1::Ping::descriptor();
    case SchemaId::kPoseInFrame: return foxglove::PoseInFrame::descriptor();
    case SchemaId::kFrameTransform: return foxglove::FrameTransform::descriptor();
    case SchemaId::kSceneUpdate: return foxglove::SceneUpdate::descriptor();
  }
  return nullptr;
}

}  // namespace

std::string ToString(SchemaId id) {
  const google::protobuf::Descriptor* d = DescriptorOf(id);
  return d ? d->name() : "unknown";
}

std::optional<SchemaId> SchemaIdFromString(std::string_view short_name) {
  for (const SchemaId id : kAllSchemaIds) {
    if (ToString(id) == short_name) return id;
  }
  return std::nullopt;
}

Schema SchemaFor(SchemaId id) {
  const google::protobuf::Descriptor* d = DescriptorOf(id);
  if (!d) std::abort();  // not an enumerator: a broken invariant
  // Dependencies first, each file once, as a FileDescriptorSet.
  google::protobuf::FileDescriptorSet set;
  std::set<std::string> seen;
  std::function<void(const google::protobuf::FileDescriptor*)> add = [&](const google::protobuf::FileDescriptor* f) {
    if (!seen.insert(f->name()).second) return;
    for (int i = 0; i < f->dependency_count(); ++i) add(f->dependency(i));
    f->CopyTo(set.add_file());
  };
  add(d->file());
  return Schema{d->full_name(), "protobuf", set.SerializeAsString()};
}

}  // namespace birdseye::wire
