#pragma once
// The birdseye.v1 messages (proto/birdseye.proto) to and from bytes: the domain types of
// core/messages, the clock ping, and the topics they travel on. core/wire is the one place where
// domain types meet generated protobuf code, so no other code includes a .pb.h; the Foxglove
// messages for logs are in core/wire/foxglove.h, the MCAP schemas in core/wire/schemas.h.
// Decoding never throws: malformed bytes, a wrong schema version or inconsistent fields give
// nullopt and a reason in *why (when why is not null). All functions are thread-safe.
#include <cstdint>
#include <optional>
#include <string>

#include "core/messages/messages.h"
#include "core/messages/services.h"

namespace birdseye::wire {

// The major version every birdseye.v1 message carries; others are rejected on decode.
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
// A node's camera preview (birdseye-node --serve: on the PUB socket at the serve port + 1).
inline constexpr const char* kTopicPreview = "birdseye/preview";

// The serialized protobuf of a message, every field set from m (event kinds as their ToString
// names).
std::string Encode(const messages::ZoneFrame& m);
std::string Encode(const messages::NodeStatus& m);
std::string Encode(const messages::WorldState& m);
std::string Encode(const messages::Event& m);
std::string Encode(const messages::Belief& m);

// The message in bytes, or nullopt and why. Rejects, besides malformed bytes and another schema
// version: a zone frame without node_id, a detection with other than 0 or 8 corner numbers or a
// non-finite pose, a covariance with other than 0 or 4 numbers.
std::optional<messages::ZoneFrame> DecodeZoneFrame(const std::string& bytes, std::string* why);
std::optional<messages::NodeStatus> DecodeNodeStatus(const std::string& bytes, std::string* why);
std::optional<messages::WorldState> DecodeWorldState(const std::string& bytes, std::string* why);
// Also rejects a kind that is not an EventKind name.
std::optional<messages::Event> DecodeEvent(const std::string& bytes, std::string* why);
// Also rejects a belief without a robot name and non-finite coordinates.
std::optional<messages::Belief> DecodeBelief(const std::string& bytes, std::string* why);

// Clock ping (see proto Ping): times in ns of the named clock.
struct Ping {
  std::string node_id;
  uint64_t id = 0;
  int64_t t1_node_ns = 0, t2_aggregator_ns = 0, t3_aggregator_ns = 0;
  // Field by field, exact.
  bool operator==(const Ping&) const = default;
};
// As the messages above.
std::string Encode(const Ping& m);
std::optional<Ping> DecodePing(const std::string& bytes, std::string* why);

// The services of core/messages/services.h, as the messages above. Decoding also rejects a
// camera request of an unknown kind, a tag outline with other than 0 or 8 corner numbers or a
// non-finite corner, a site request without node_id, and a site file whose path is absolute or
// leaves the site ("..").
std::string Encode(const messages::CameraRequest& m);
std::string Encode(const messages::CameraReply& m);
std::string Encode(const messages::Preview& m);
std::string Encode(const messages::SiteRequest& m);
std::string Encode(const messages::SiteReply& m);
std::optional<messages::CameraRequest> DecodeCameraRequest(const std::string& bytes, std::string* why);
std::optional<messages::CameraReply> DecodeCameraReply(const std::string& bytes, std::string* why);
std::optional<messages::Preview> DecodePreview(const std::string& bytes, std::string* why);
std::optional<messages::SiteRequest> DecodeSiteRequest(const std::string& bytes, std::string* why);
std::optional<messages::SiteReply> DecodeSiteReply(const std::string& bytes, std::string* why);

}  // namespace birdseye::wire
