#pragma once
// Reading the aggregator's recordings: a recording is one MCAP segment or a folder of them
// (named so that name order is time order). Crashed segments are read up to where they end.
#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace birdseye::record {

// Segment files of path (itself, or the .mcap files of a folder, sorted); empty when none.
std::vector<std::string> Segments(const std::string& path);

struct LogMessage {
  std::string topic;
  uint64_t log_time_ns = 0;
  std::string data;
};

struct LogReadStats {
  size_t segments = 0;
  size_t incomplete_segments = 0;  // ended early (the recorder was killed); read up to the break
  size_t damaged_chunks = 0;       // chunks skipped (CRC mismatch, malformed inside), named on stderr
};

// Messages on the given topics from every segment, in log-time order (stable). Shows progress
// on stderr when there is more than one segment.
std::vector<LogMessage> ReadTopics(const std::vector<std::string>& segments, const std::set<std::string>& topics,
                                   LogReadStats* stats = nullptr);

}  // namespace birdseye::record
