#include "fleet/status_command.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <stdexcept>

#include <zmq.hpp>

#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/journal.h"
#include "core/util/logging.h"
#include "core/util/rate_limiter.h"
#include "core/util/service.h"
#include "core/wire/wire.h"

namespace birdseye::fleet {

namespace {

// Takes every message waiting on sub into *heard (receipt times on the monotonic clock); counts
// malformed ones and logs them at a limited rate. Never blocks.
void Drain(zmq::socket_t* sub, const std::string& endpoint, Heard* heard, util::RateLimiter* warn) {
  zmq::message_t topic, body;
  while (sub->recv(topic, zmq::recv_flags::dontwait)) {
    const int64_t now = util::MonotonicNs();
    const std::string t = topic.to_string();
    std::string why;
    bool ok = topic.more() && sub->recv(body, zmq::recv_flags::dontwait);
    if (!ok) {
      why = "no body after the topic";
    } else if (t == wire::kTopicStatus) {
      const auto s = wire::DecodeNodeStatus(body.to_string(), &why);
      ok = s && heard->Feed(*s, now);
      if (s && !ok) why = "a status without node_id";
    } else if (t == wire::kTopicWorld) {
      const auto w = wire::DecodeWorldState(body.to_string(), &why);
      if (w) heard->Feed(*w, now);
      ok = w.has_value();
    } else {
      continue;  // another topic sharing a subscribed prefix
    }
    if (!ok) {
      ++heard->malformed;
      if (warn->Allow(now)) BE_LOG_WARN("birdseye-fleet: {}: malformed {} message ({} so far): {}", endpoint, t, heard->malformed, why);
    }
  }
}

// Receives on sub until `seconds` have passed or a stop is requested (SIGINT, SIGTERM).
void Listen(zmq::socket_t* sub, double seconds, const std::string& endpoint, Heard* heard, util::RateLimiter* warn) {
  const int64_t end_ns = util::MonotonicNs() + static_cast<int64_t>(seconds * 1e9);
  while (!util::StopRequested()) {
    const int64_t left_ns = end_ns - util::MonotonicNs();
    if (left_ns <= 0) break;
    zmq::pollitem_t item{static_cast<void*>(*sub), 0, ZMQ_POLLIN, 0};
    try {
      // Short polls so that Ctrl-C is seen promptly.
      if (zmq::poll(&item, 1, std::chrono::milliseconds(std::min<int64_t>(100, left_ns / 1'000'000 + 1))) > 0) {
        Drain(sub, endpoint, heard, warn);
      }
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) throw;  // a signal interrupted the wait: the loop sees the stop
    }
  }
}

// One report on stdout: the table or one JSON line; with clear, the terminal cleared first.
void Print(const FleetReport& report, const StatusOptions& o, bool clear) {
  if (o.json) {
    std::printf("%s\n", ToJson(report).c_str());
  } else {
    if (clear) std::fputs("\033[H\033[2J", stdout);
    std::fputs(ToText(report).c_str(), stdout);
    if (o.watch) std::printf("(every %.1f s; Ctrl-C to stop)\n\n", o.interval_s);
  }
  std::fflush(stdout);
}

}  // namespace

bool StatusOptions::Check(std::string* why) const {
  if (aggregator.empty()) return util::Reject(why, "--aggregator must name the aggregator's publish endpoint, e.g. tcp://HOST:5556");
  if (!(listen_s > 0 && listen_s <= 3600)) {
    return util::Reject(why, "--listen must be within (0, 3600] s, got " + util::FormatNumber(listen_s));
  }
  if (!(interval_s > 0 && interval_s <= 3600)) {
    return util::Reject(why, "--interval must be within (0, 3600] s, got " + util::FormatNumber(interval_s));
  }
  return verdict.Check(why) && keys.Check(why);
}

int RunStatus(const StatusOptions& o) {
  std::string why;
  if (!o.Check(&why)) {
    util::PrintError("birdseye-fleet", why);
    return 2;
  }
  zmq::context_t context;
  zmq::socket_t sub(context, zmq::socket_type::sub);
  sub.set(zmq::sockopt::linger, 0);
  sub.set(zmq::sockopt::subscribe, wire::kTopicStatus);
  sub.set(zmq::sockopt::subscribe, wire::kTopicWorld);
  net::Secure(&sub, net::SocketKind::kWorld, o.keys.Load());
  try {
    sub.connect(o.aggregator);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("--aggregator: cannot connect to '" + o.aggregator + "': " + e.what());
  }
  if (o.watch) util::InstallStopSignals();
  const bool terminal = isatty(STDOUT_FILENO) == 1;
  Heard heard;
  util::RateLimiter warn;
  Listen(&sub, o.listen_s, o.aggregator, &heard, &warn);
  while (true) {
    const FleetReport report = Judge(heard, util::MonotonicNs(), o.aggregator, o.verdict);
    if (!o.watch) {
      // Unreachable: the table would be empty; JSON still answers for monitoring.
      if (o.json || report.verdict != Verdict::kUnreachable) Print(report, o, false);
      if (report.verdict == Verdict::kUnreachable) {
        util::PrintError("birdseye-fleet", report.summary + "; listened " + util::FormatNumber(o.listen_s) + " s");
      }
      return static_cast<int>(report.verdict);
    }
    if (util::StopRequested()) return 0;
    Print(report, o, terminal && !o.json);
    Listen(&sub, o.interval_s, o.aggregator, &heard, &warn);
    if (util::StopRequested()) return 0;
  }
}

}  // namespace birdseye::fleet
