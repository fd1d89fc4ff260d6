#pragma once
// The aggregator's health as Prometheus text metrics (exposition format 0.0.4), free of sockets:
// the main loop fills a MetricsState from the ingest router, the latest world state and the
// recorder, publishes it to a MetricsBoard at its tick rate, and the HTTP thread
// (aggregator/metrics_server.h) renders the latest one with RenderMetrics. Names carry the
// `birdseye_` prefix and their unit (`_seconds`, `_bytes`, `_celsius`, `_pixels`; `_total` for
// counters); labels are `node`, `robot`, `topic`, `reason`, `state`, `version`, `calibration`.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "aggregator/ingest_router.h"
#include "core/messages/messages.h"
#include "core/record/recorder.h"

namespace birdseye::aggregator {

// What the recorder has written since the aggregator started.
struct RecordingCounters {
  bool enabled = false;   // false: --record "" (the recording families are left out)
  uint64_t bytes = 0;     // bytes in the segments written, closed ones in full, the open one so far
  uint64_t segments = 0;  // segments opened
  uint64_t messages = 0;  // messages written
  uint64_t write_errors = 0;      // failed writes, fsyncs and segment opens (record::RecorderFaults)
  uint64_t dropped_messages = 0;  // messages lost to a write outage (the buffer full, or still held at close)
  double outage_seconds = 0;      // time not recording because of write failures, s
  bool paused = false;            // in a write outage now: messages wait in the buffer
  uint64_t buffered_bytes = 0;    // their bytes now, B
};

// Copies the recorder's faults (write errors, drops, outage time, paused, buffered bytes) into *counters.
void SetFaults(const record::RecorderFaults& faults, RecordingCounters* counters);

// The recording's trouble for the systemd STATUS line: "" while nothing ever failed; else
// ", recording paused 12 s (340 held, 5 dropped, 3 write errors)" during an outage and
// ", recording: 3 write errors, 5 dropped, 12 s paused" after.
std::string RecordingStatus(const record::RecorderFaults& faults);

// Everything one scrape shows, as of now_ns.
struct MetricsState {
  std::string version;   // birdseye_build_info's version label
  int64_t start_ns = 0;  // when the aggregator started, aggregator (wall) clock, ns
  int64_t now_ns = 0;    // when this state was taken, same clock; ages are relative to it
  IngestSummary ingest;  // the router's counters
  messages::WorldState world;                                 // the latest tick's world
  std::map<std::string, NodeStatusReceived> node_statuses;  // node -> its latest status
  std::vector<std::string> robots;  // the layout's robots (shown before their first track)
  RecordingCounters recording;
  uint64_t auth_denied = 0;  // CURVE handshakes denied by the ZAP handler (keys on; 0 with keys off)
};

// The version birdseye_build_info shows: the project version and git describe baked in at build
// time (util::ProjectVersion, util::GitDescribe), e.g. "0.1.0 (git 8242bbf)".
std::string MetricsBuildVersion();

// The state to publish after a tick: router's counters and node statuses, the tick's world,
// the layout's robot names, recording's counters, the start time and now_ns (aggregator clock).
MetricsState MetricsStateOf(const IngestRouter& router, messages::WorldState world, const field::FieldLayout& layout,
                            const RecordingCounters& recording, int64_t start_ns, int64_t now_ns);

// The exposition text of state: HELP and TYPE once per family, then its samples, one series per
// node / robot / topic / reason, sorted by label; unknown values (a node's status not received
// yet, a NaN temperature) are written as NaN. Ends with a line feed.
std::string RenderMetrics(const MetricsState& state);

// value as the text format's label value: \ " and line feed escaped as \\ \" \n.
std::string EscapeLabelValue(std::string_view value);
// value as the text format writes a float: shortest round-trip decimal, NaN, +Inf, -Inf.
std::string FormatMetricValue(double value);

// The latest MetricsState, handed from the main loop to the HTTP thread. Thread-safe.
class MetricsBoard {
 public:
  // Replaces the state (moved in).
  void Publish(MetricsState state);
  // A copy of the latest state (a default one before the first Publish).
  MetricsState Latest() const;

 private:
  mutable std::mutex mutex_;
  MetricsState state_;
};

}  // namespace birdseye::aggregator
