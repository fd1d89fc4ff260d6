#include "core/util/service.h"

#include <systemd/sd-daemon.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>

#include <spdlog/fmt/fmt.h>

namespace birdseye::util {

ServiceNotifier::ServiceNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = socket && *socket;
  uint64_t usec = 0;
  // sd_watchdog_enabled checks WATCHDOG_PID against this process, so a child that inherited the
  // environment does not ping for its parent. unset_environment=0: the tests read it again.
  if (enabled_ && sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    watchdog_interval_ns_ = static_cast<int64_t>(usec) * 1000 / 2;
  }
}

void ServiceNotifier::Send(const std::string& state) {
  if (!enabled_) return;
  sd_notify(0, state.c_str());
}

void ServiceNotifier::Ready() { Send("READY=1"); }

void ServiceNotifier::Status(const std::string& text) {
  std::string line = text;
  std::replace(line.begin(), line.end(), '\n', ' ');
  Send("STATUS=" + line);
}

bool ServiceNotifier::Watchdog(int64_t now_ns) {
  if (!WatchdogEnabled()) return false;
  int64_t last = last_ping_ns_.load();
  if (pinged_.load() && now_ns - last < watchdog_interval_ns_) return false;
  // One caller wins when two threads race for the same slot.
  if (!last_ping_ns_.compare_exchange_strong(last, now_ns)) return false;
  pinged_ = true;
  ++pings_;
  Send("WATCHDOG=1");
  return true;
}

void ServiceNotifier::Stopping() { Send("STOPPING=1"); }

bool StallWatchOptions::Check(std::string* why) const {
  if (stall_timeout_s >= 0.1 && stall_timeout_s <= 3600) return true;
  if (why) *why = fmt::format("--stall-timeout: expected 0.1..3600 s, got {}", stall_timeout_s);
  return false;
}

bool StallWatch::Frame(int64_t now_ns) {
  last_frame_ns_ = now_ns;
  const bool recovered = stalled_;
  stalled_ = false;
  return recovered;
}

StallWatch::State StallWatch::Tick(int64_t now_ns) {
  if (now_ns - last_frame_ns_ <= timeout_ns_) return State::kHealthy;
  if (stalled_) return State::kStalled;
  stalled_ = true;
  return State::kStalledNow;
}

namespace {
std::atomic<bool> g_stop{false};
extern "C" void OnStopSignal(int) { g_stop = true; }
}  // namespace

void InstallStopSignals() {
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
}

bool StopRequested() { return g_stop.load(); }

std::atomic<bool>* StopFlag() { return &g_stop; }

}  // namespace birdseye::util
