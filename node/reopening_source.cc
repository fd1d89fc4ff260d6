#include "node/reopening_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"

namespace birdseye::node {
namespace {

SourceResult Idle() {
  SourceResult r;
  r.status = SourceResult::Status::kIdle;
  return r;
}

int64_t Ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

}  // namespace

bool ReopenOptions::Check(std::string* why) const {
  using util::FormatNumber, util::Reject;
  if (!(after_s >= 0.1 && after_s <= 3600)) return Reject(why, "reopen_after: expected 0.1..3600 s, got " + FormatNumber(after_s));
  if (!(backoff_s >= 0.01 && backoff_s <= 3600)) return Reject(why, "backoff: expected 0.01..3600 s, got " + FormatNumber(backoff_s));
  if (!(backoff_max_s >= backoff_s && backoff_max_s <= 3600)) {
    return Reject(why, "backoff_max: expected backoff (" + FormatNumber(backoff_s) + ")..3600 s, got " + FormatNumber(backoff_max_s));
  }
  if (!(idle_s >= 0.001 && idle_s <= 10)) return Reject(why, "idle: expected 0.001..10 s, got " + FormatNumber(idle_s));
  return true;
}

double BackoffDelayS(const ReopenOptions& options, int attempt) {
  // 2^62 s is past any backoff_max_s; stop doubling before the exponent overflows.
  return std::min(options.backoff_max_s, options.backoff_s * std::ldexp(1.0, std::clamp(attempt - 1, 0, 62)));
}

ReopenClock ReopenClock::Real() {
  return {[] { return util::MonotonicNs(); }, [](int64_t ns) { std::this_thread::sleep_for(std::chrono::nanoseconds(ns)); }};
}

ReopeningSource::ReopeningSource(std::unique_ptr<FrameSource> inner, SourceOpener open, const ReopenOptions& options, ReopenClock clock)
    : inner_(std::move(inner)), open_(std::move(open)), options_(options), clock_(std::move(clock)) {
  std::string why;
  if (!options_.Check(&why)) throw std::invalid_argument(why);
  if (!inner_ || !open_ || !clock_.now_ns || !clock_.sleep_ns) throw std::invalid_argument("ReopeningSource: needs a source, an opener and a clock");
  description_ = inner_->Describe();
  last_frame_ns_ = clock_.now_ns();
}

void ReopeningSource::Fail(const std::string& why, int64_t now_ns) {
  if (inner_) {
    dropped_closed_ += inner_->dropped();
    inner_.reset();
  }
  error_ = why;
  if (!reopening_) {
    reopening_ = true;
    outage_start_ns_ = now_ns;
    BE_LOG_WARN("{}: {}; reopening it with back-off ({}..{} s)", description_, why, options_.backoff_s, options_.backoff_max_s);
  }
  ++attempt_;
  next_attempt_ns_ = now_ns + Ns(BackoffDelayS(options_, attempt_));
}

SourceResult ReopeningSource::Next() {
  if (inner_) {
    SourceResult r = inner_->Next();
    const int64_t now = clock_.now_ns();
    switch (r.status) {
      case SourceResult::Status::kFrame:
        if (reopening_) {
          BE_LOG_INFO("{}: frames again after {:.1f} s ({} reopen attempts)", description_, (now - outage_start_ns_) * 1e-9, attempt_);
          reopening_ = false;
          attempt_ = 0;
          error_.clear();
        }
        last_frame_ns_ = now;
        r.frame.seq = seq_++;
        return r;
      case SourceResult::Status::kBadFrame:
        last_frame_ns_ = now;  // the camera delivers, if badly
        return r;
      case SourceResult::Status::kEnd:
        Fail(r.error.empty() ? "the source ended" : r.error, now);
        return Idle();
      case SourceResult::Status::kIdle:
        if (now - last_frame_ns_ >= Ns(options_.after_s)) Fail("no frame for " + util::FormatNumber(options_.after_s) + " s", now);
        return Idle();
    }
  }
  int64_t now = clock_.now_ns();
  if (now < next_attempt_ns_) {
    clock_.sleep_ns(std::min(next_attempt_ns_ - now, Ns(options_.idle_s)));
    now = clock_.now_ns();
    if (now < next_attempt_ns_) return Idle();
  }
  try {
    inner_ = open_();
    if (!inner_) throw std::runtime_error("the source could not be opened");
    ++reopens_;
    last_frame_ns_ = now;
  } catch (const std::exception& e) {
    inner_.reset();
    Fail(e.what(), now);
  }
  return Idle();
}

uint64_t ReopeningSource::dropped() const { return dropped_closed_ + (inner_ ? inner_->dropped() : 0); }

SourceHealth ReopeningSource::health() const {
  SourceHealth h;
  h.reopening = reopening_;
  h.reopens = reopens_;
  if (reopening_) h.error = error_;
  return h;
}

std::string ReopeningSource::Describe() const { return description_ + " (reopened on failure)"; }

}  // namespace birdseye::node
