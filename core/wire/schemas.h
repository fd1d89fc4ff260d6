#pragma once
// The MCAP schemas of the messages birdseye logs: for each message type its full protobuf name
// and a serialized google.protobuf.FileDescriptorSet holding its .proto file and every
// dependency, so that a reader decodes a recording without birdseye's sources.
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace birdseye::wire {

// A message type birdseye writes to MCAP: the birdseye.v1 ones (core/wire/wire.h) and the
// Foxglove ones (core/wire/foxglove.h).
enum class SchemaId {
  kZoneFrame,
  kNodeStatus,
  kWorldState,
  kEvent,
  kBelief,
  kPing,
  kPoseInFrame,
  kFrameTransform,
  kSceneUpdate,
};
// Every id, in declaration order.
inline constexpr std::array<SchemaId, 9> kAllSchemaIds = {
    SchemaId::kZoneFrame, SchemaId::kNodeStatus,  SchemaId::kWorldState,     SchemaId::kEvent,      SchemaId::kBelief,
    SchemaId::kPing,      SchemaId::kPoseInFrame, SchemaId::kFrameTransform, SchemaId::kSceneUpdate};
// The short name: "ZoneFrame", "NodeStatus", ..., "SceneUpdate" (the message name without its
// package).
std::string ToString(SchemaId id);
// The id of a short name; nullopt for any other string (exact, case-sensitive).
std::optional<SchemaId> SchemaIdFromString(std::string_view short_name);

// An MCAP schema record's content.
struct Schema {
  std::string name;                   // full name, e.g. "birdseye.v1.WorldState", "foxglove.PoseInFrame"
  std::string encoding = "protobuf";  // MCAP schema encoding
  std::string data;                   // serialized FileDescriptorSet, dependencies first
};
// The schema of a type. Thread-safe.
Schema SchemaFor(SchemaId id);

}  // namespace birdseye::wire
