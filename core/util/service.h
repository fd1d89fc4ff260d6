#pragma once
// Running under systemd (Type=notify, WatchdogSec=): the sd_notify messages a service sends, the
// stall rule that decides when the node stops feeding the watchdog, and the SIGINT/SIGTERM flag
// the main loops poll. Everything is a no-op outside systemd (NOTIFY_SOCKET unset), so the same
// binaries run from a shell, the tests and a unit.
#include <atomic>
#include <cstdint>
#include <string>

namespace birdseye::util {

// sd_notify(3) for one process. Reads NOTIFY_SOCKET and WATCHDOG_USEC (with WATCHDOG_PID, as
// sd_watchdog_enabled(3) does) once, at construction. Thread-safe: every call is one datagram
// and Watchdog()'s rate limit is an atomic.
class ServiceNotifier {
 public:
  ServiceNotifier();
  // True when NOTIFY_SOCKET is set, i.e. systemd (or a test) listens.
  bool enabled() const { return enabled_; }
  // True when systemd asked for watchdog pings (WATCHDOG_USEC set, for this pid).
  bool WatchdogEnabled() const { return watchdog_interval_ns_ > 0; }
  // Half of WATCHDOG_USEC, ns: the least time between two pings Watchdog() sends; 0 without one.
  int64_t watchdog_interval_ns() const { return watchdog_interval_ns_; }
  // READY=1: start-up is done (sockets bound, source open, recorder open).
  void Ready();
  // STATUS=text: one line shown by systemctl status (newlines become spaces).
  void Status(const std::string& text);
  // WATCHDOG=1 when the watchdog is enabled and at least watchdog_interval_ns() passed since the
  // last one sent (now_ns: any monotonic clock, e.g. MonotonicNs()); true when one was sent.
  bool Watchdog(int64_t now_ns);
  // STOPPING=1: shutdown began (after SIGTERM/SIGINT or the end of the run).
  void Stopping();
  // Pings sent by Watchdog() so far.
  uint64_t watchdog_pings() const { return pings_.load(); }

 private:
  void Send(const std::string& state);
  bool enabled_ = false;
  int64_t watchdog_interval_ns_ = 0;
  std::atomic<int64_t> last_ping_ns_{0};
  std::atomic<bool> pinged_{false};
  std::atomic<uint64_t> pings_{0};
};

// The node's stall rule: a source that has delivered no frame for longer than stall_timeout_s
// is stalled, and the watchdog goes unfed until frames come again, so systemd restarts a node
// whose camera went silent or whose loop hangs. Pure: the caller passes the time.
struct StallWatchOptions {
  double stall_timeout_s = 10;  // --stall-timeout: longest gap between frames before the node counts as stalled, s (0.1..3600)

  // False with "--stall-timeout: expected 0.1..3600 s, got X" in *why.
  bool Check(std::string* why = nullptr) const;
};

// Not thread-safe by itself; the node guards it with its own lock.
class StallWatch {
 public:
  // What Tick() found.
  enum class State {
    kHealthy,     // a frame within the timeout (or still starting: the clock runs from Start())
    kStalledNow,  // the gap just passed the timeout: warn once
    kStalled,     // still stalled, already reported
  };
  explicit StallWatch(const StallWatchOptions& options = {}) : timeout_ns_(static_cast<int64_t>(options.stall_timeout_s * 1e9)) {}
  // Starts the clock at now_ns (the source just opened): the first frame is due within the timeout.
  void Start(int64_t now_ns) { last_frame_ns_ = now_ns; stalled_ = false; }
  // A frame arrived at now_ns; returns true when it ends a stall (log the recovery).
  bool Frame(int64_t now_ns);
  // The state at now_ns (same clock as Frame and Start).
  State Tick(int64_t now_ns);
  // ns since the last frame (or Start) at now_ns.
  int64_t silent_ns(int64_t now_ns) const { return now_ns - last_frame_ns_; }

 private:
  int64_t timeout_ns_;
  int64_t last_frame_ns_ = 0;
  bool stalled_ = false;
};

// Installs SIGINT and SIGTERM handlers that set the flag StopRequested() reads (the previous
// handlers are replaced). Call once from main before the loop.
void InstallStopSignals();
// True once SIGINT or SIGTERM arrived after InstallStopSignals(); async-signal-safe to set.
bool StopRequested();
// The flag itself, for loops that take an std::atomic<bool>* (the aggregator's RunAggregator).
std::atomic<bool>* StopFlag();

}  // namespace birdseye::util
