#pragma once
// The node's one conversion from a pipeline result (core/pipeline) to the message it sends
// (core/messages): kept here so that the message types do not depend on the detector.
#include <cstdint>
#include <string>

#include "core/messages/messages.h"
#include "core/pipeline/zone_pipeline.h"

namespace birdseye::node {

// The zone frame for one pipeline result: robot detections with raw corners, poses and
// covariances as the pipeline gave them; image size in px; times as the result's (node clock),
// each detection with its own capture instant.
messages::ZoneFrame FrameMessage(const pipeline::ZoneFrameResult& r, const std::string& node_id, uint32_t width,
                                 uint32_t height);

}  // namespace birdseye::node
