#pragma once
// Foxglove well-known messages (proto/foxglove, field numbers as foxglove/schemas) that birdseye
// writes to its MCAP logs so that Foxglove shows robots and the map without a birdseye plug-in.
// All in the "polygon" frame; timestamps are the given aggregator-clock ns. Encoding only (the
// tests decode with the generated classes). All functions are thread-safe.
#include <cstdint>
#include <string>

#include "core/field/field_layout.h"
#include "core/messages/messages.h"

namespace birdseye::wire {

// The frame every Foxglove message of birdseye is expressed in.
inline constexpr const char* kFoxgloveFrame = "polygon";

// foxglove.PoseInFrame of a track at t_ns: position (x, y, 0), orientation the quaternion of a
// rotation by the track's yaw about +z.
std::string EncodePoseInFrame(const messages::Track& track, int64_t t_ns);
// foxglove.FrameTransform "polygon" -> the track's robot name at t_ns, same translation and
// rotation as EncodePoseInFrame.
std::string EncodeFrameTransform(const messages::Track& track, int64_t t_ns);
// foxglove.SceneUpdate at state.t_ns: an entity "map" (the polygon outline as a line loop when
// the layout has a size, each floor tag as a flat square cube centred on the tag) and one entity
// "robot/<name>" per track (a cylinder of the robot's footprint radius, 0.08 m when unknown, as
// tall as its tag, and the name as a billboard text above it).
std::string EncodeSceneUpdate(const field::FieldLayout& layout, const messages::WorldState& state);

}  // namespace birdseye::wire
