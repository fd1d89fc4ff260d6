#include "core/record/log_reader.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "core/record/mcap.h"

namespace birdseye::record {

namespace fs = std::filesystem;

std::vector<std::string> Segments(const std::string& path) {
  std::vector<std::string> out;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    for (const auto& e : fs::directory_iterator(path, ec)) {
      if (e.path().extension() == ".mcap") out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end());
  } else if (fs::is_regular_file(path, ec)) {
    out.push_back(path);
  }
  return out;
}

std::vector<LogMessage> ReadTopics(const std::vector<std::string>& segments, const std::set<std::string>& topics,
                                   LogReadStats* stats) {
  std::vector<LogMessage> out;
  LogReadStats st;
  for (size_t i = 0; i < segments.size(); ++i) {
    auto c = ReadMcap(segments[i]);
    ++st.segments;
    if (!c.complete) ++st.incomplete_segments;
    st.damaged_chunks += c.damaged_chunks;
    if (c.damaged_chunks) {
      std::fprintf(stderr, "%s: %zu damaged chunk(s) skipped, first %s\n", segments[i].c_str(), c.damaged_chunks,
                   c.damage.c_str());
    }
    for (auto& m : c.messages) {
      const auto ch = c.channels.find(m.channel_id);
      if (ch == c.channels.end() || !topics.count(ch->second.topic)) continue;
      out.push_back({ch->second.topic, m.log_time_ns, std::move(m.data)});
    }
    if (segments.size() > 1) std::fprintf(stderr, "\rread %zu/%zu segments", i + 1, segments.size());
  }
  if (segments.size() > 1) std::fprintf(stderr, "\n");
  std::stable_sort(out.begin(), out.end(), [](const LogMessage& a, const LogMessage& b) { return a.log_time_ns < b.log_time_ns; });
  if (stats) *stats = st;
  return out;
}

}  // namespace birdseye::record
