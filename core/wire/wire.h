#pragma once
// The one place where domain types meet the generated protobuf code (proto/birdseye.proto).
// Everything here works on serialized bytes, so no other code includes a .pb.h. Decoding never
// throws: malformed bytes, a wrong schema version or inconsistent fields give nullopt and a
// reason.
#include <optional>
#include <string>

#include "core/field/field_layout.h"
#include "core/messages/messages.h"

namespace birdseye::wire {

inline constexpr int kSchemaVersion = 1;

// ZeroMQ topics (first frame of each multipart message) and MCAP channel topics.
inline constexpr const char* kTopicFrame = "birdseye/frame";
inline constexpr const char* kTopicStatus = "birdseye/status";
inline constexpr const char* kTopicWorld = "birdseye/world";
inline constexpr const char* kTopicEvent = "birdseye/event";
inline constexpr const char* kTopicPing = "birdseye/ping";
// Low-latency path: the tracks a zone frame just updated, published as soon as it is fused
// (a WorldState holding only those tracks).
inline constexpr const char* kTopicTrack = "birdseye/track";
// Robots' own estimates, pushed to the aggregator's ingest endpoint and logged under this topic.
inline constexpr const char* kTopicBelief = "birdseye/belief";

std::string Encode(const messages::ZoneFrame& m);
std::string Encode(const messages::NodeStatus& m);
std::string Encode(const messages::WorldState& m);
std::string Encode(const messages::Event& m);
std::string Encode(const messages::Belief& m);

std::optional<messages::ZoneFrame> DecodeZoneFrame(const std::string& bytes, std::string* why);
std::optional<messages::NodeStatus> DecodeNodeStatus(const std::string& bytes, std::string* why);
std::optional<messages::WorldState> DecodeWorldState(const std::string& bytes, std::string* why);
std::optional<messages::Event> DecodeEvent(const std::string& bytes, std::string* why);
// Also rejects a belief without a robot name and non-finite coordinates.
std::optional<messages::Belief> DecodeBelief(const std::string& bytes, std::string* why);

// Clock ping (see proto Ping): times in ns of the named clock.
struct Ping {
  std::string node_id;
  uint64_t id = 0;
  int64_t t1_node_ns = 0, t2_aggregator_ns = 0, t3_aggregator_ns = 0;
};
std::string Encode(const Ping& m);
std::optional<Ping> DecodePing(const std::string& bytes, std::string* why);

// Foxglove well-known messages for logs: a robot's pose, its transform from "polygon", and the
// map (floor tags as flat squares, robots as labelled cylinders).
std::string EncodePoseInFrame(const messages::Track& track, int64_t t_ns);
std::string EncodeFrameTransform(const messages::Track& track, int64_t t_ns);
std::string EncodeSceneUpdate(const field::FieldLayout& layout, const messages::WorldState& state);

// The schema of a message type for MCAP: its full name and a serialized
// google.protobuf.FileDescriptorSet holding its file and every dependency.
struct Schema {
  std::string name;  // e.g. "birdseye.v1.WorldState", "foxglove.PoseInFrame"
  std::string encoding = "protobuf";
  std::string data;
};
// Names: ZoneFrame, NodeStatus, WorldState, Event, Belief, PoseInFrame, FrameTransform, SceneUpdate.
std::optional<Schema> SchemaFor(const std::string& short_name);

}  // namespace birdseye::wire
