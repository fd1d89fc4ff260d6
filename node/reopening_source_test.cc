#include "node/reopening_source.h"

#include <deque>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::node {
namespace {

constexpr int64_t kSecond = 1'000'000'000;

// A fake monotonic clock; sleeping advances it.
struct FakeTime {
  int64_t now = 100 * kSecond;
  std::vector<int64_t> sleeps;
  ReopenClock Clock() {
    return {[this] { return now; }, [this](int64_t ns) {
              sleeps.push_back(ns);
              now += ns;
            }};
  }
};

// A live source playing a script: 'f' a frame, 'i' idle (half a second passes), 'e' the end
// with an error, 'b' a bad frame; idle forever after the script.
class ScriptedSource : public FrameSource {
 public:
  ScriptedSource(FakeTime* time, std::string script, uint64_t dropped = 0) : time_(time), script_(std::move(script)), dropped_(dropped) {}
  SourceResult Next() override {
    const char step = next_ < script_.size() ? script_[next_++] : 'i';
    SourceResult r;
    if (step == 'f') {
      r.status = SourceResult::Status::kFrame;
      r.frame.seq = 1000 + frames_++;  // inner numbering, replaced by the wrapper's
      r.frame.t_capture_ns = time_->now;
    } else if (step == 'b') {
      r.status = SourceResult::Status::kBadFrame;
      r.error = "bad";
    } else if (step == 'e') {
      r.error = "camera unplugged";
    } else {
      time_->now += kSecond / 2;
      r.status = SourceResult::Status::kIdle;
    }
    return r;
  }
  bool live() const override { return true; }
  uint64_t dropped() const override { return dropped_; }
  std::string Describe() const override { return "fake"; }

 private:
  FakeTime* time_;
  std::string script_;
  size_t next_ = 0;
  uint64_t frames_ = 0, dropped_;
};

// An opener that fails `failures` times, then returns sources playing `scripts` in turn; records
// the time of each call.
struct FakeOpener {
  FakeTime* time;
  int failures = 0;
  std::deque<std::string> scripts{};
  std::vector<int64_t> calls{};
  SourceOpener Opener() {
    return [this]() -> std::unique_ptr<FrameSource> {
      calls.push_back(time->now);
      if (failures > 0) {
        --failures;
        throw std::runtime_error("no such device");
      }
      std::string script = scripts.empty() ? "" : scripts.front();
      if (!scripts.empty()) scripts.pop_front();
      return std::make_unique<ScriptedSource>(time, script, 2);
    };
  }
};

ReopenOptions Options() {
  ReopenOptions o;
  o.after_s = 2;
  o.backoff_s = 0.5;
  o.backoff_max_s = 30;
  o.idle_s = 10;  // one Next() sleeps a whole delay (these are at most 4 s)
  return o;
}

TEST(BackoffDelayS, DoublesFromTheFirstDelayUpToTheMost) {
  ReopenOptions o;
  std::vector<double> delays;
  for (int attempt = 1; attempt <= 9; ++attempt) delays.push_back(BackoffDelayS(o, attempt));
  EXPECT_EQ(delays, (std::vector<double>{0.5, 1, 2, 4, 8, 16, 30, 30, 30}));
  EXPECT_EQ(BackoffDelayS(o, 100000), 30);
}

TEST(ReopenOptions, CheckNamesTheParameterAndItsRange) {
  std::string why;
  EXPECT_TRUE(ReopenOptions{}.Check(&why));
  ReopenOptions o;
  o.after_s = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "reopen_after: expected 0.1..3600 s, got 0");
  o = {};
  o.backoff_max_s = 0.25;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "backoff_max: expected backoff (0.5)..3600 s, got 0.25");
  o = {};
  o.backoff_s = std::nan("");
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("backoff: expected 0.01..3600 s", 0), 0u) << why;
}

TEST(ReopeningSource, AnEndedSourceIsReopenedWithDoublingDelaysAndFramesResume) {
  FakeTime time;
  FakeOpener opener{&time, 2, {"fbff"}};
  ReopeningSource source(std::make_unique<ScriptedSource>(&time, "fffe", 5), opener.Opener(), Options(), time.Clock());
  std::vector<uint64_t> seqs;
  int64_t ended_at = 0;
  bool saw_error = false;
  for (int i = 0; i < 100 && seqs.size() < 6; ++i) {
    const SourceResult r = source.Next();
    if (r.status == SourceResult::Status::kFrame) seqs.push_back(r.frame.seq);
    if (seqs.size() == 3 && ended_at == 0 && source.health().reopening) ended_at = time.now;
    const SourceHealth h = source.health();
    if (h.reopening && h.error == "no such device") saw_error = true;
    if (!opener.calls.empty() && seqs.size() < 4) {
      EXPECT_TRUE(h.reopening);
      EXPECT_FALSE(h.error.empty());
    }
  }
  // Frames numbered without a gap across the reopen.
  EXPECT_EQ(seqs, (std::vector<uint64_t>{0, 1, 2, 3, 4, 5}));
  // Attempts 0.5 s, then 1 s, then 2 s apart from the end.
  ASSERT_EQ(opener.calls.size(), 3u);
  EXPECT_EQ(opener.calls[0] - ended_at, kSecond / 2);
  EXPECT_EQ(opener.calls[1] - opener.calls[0], kSecond);
  EXPECT_EQ(opener.calls[2] - opener.calls[1], 2 * kSecond);
  EXPECT_TRUE(saw_error);
  const SourceHealth h = source.health();
  EXPECT_FALSE(h.reopening);
  EXPECT_EQ(h.reopens, 1u);
  EXPECT_EQ(h.error, "");
  EXPECT_EQ(source.dropped(), 5u + 2u);  // the closed source's and the open one's
}

TEST(ReopeningSource, ASilentSourceCountsAsFailedAfterReopenAfterAndTheDelayKeepsDoubling) {
  FakeTime time;
  // Two reopened sources that stay silent, then one that delivers.
  FakeOpener opener{&time, 0, {"", "", "ff"}};
  ReopeningSource source(std::make_unique<ScriptedSource>(&time, "f"), opener.Opener(), Options(), time.Clock());
  int frames = 0;
  std::vector<std::string> errors;
  for (int i = 0; i < 200 && frames < 3; ++i) {
    const SourceResult r = source.Next();
    EXPECT_NE(r.status, SourceResult::Status::kEnd);
    if (r.status == SourceResult::Status::kFrame) ++frames;
    if (source.health().reopening && (errors.empty() || errors.back() != source.health().error)) errors.push_back(source.health().error);
  }
  EXPECT_EQ(frames, 3);
  ASSERT_EQ(opener.calls.size(), 3u);
  // Silent for reopen_after (2 s: four idle half-seconds), then the next delay: 0.5, 1, 2 s.
  EXPECT_EQ(opener.calls[0], 100 * kSecond + 2 * kSecond + kSecond / 2);
  EXPECT_EQ(opener.calls[1] - opener.calls[0], 2 * kSecond + kSecond);
  EXPECT_EQ(opener.calls[2] - opener.calls[1], 2 * kSecond + 2 * kSecond);
  EXPECT_EQ(errors, (std::vector<std::string>{"no frame for 2 s"}));
  EXPECT_EQ(source.health().reopens, 3u);
  EXPECT_FALSE(source.health().reopening);
}

TEST(ReopeningSource, NextReturnsIdleAtLeastEveryIdleSecondsDuringALongDelay) {
  FakeTime time;
  FakeOpener opener{&time, 1000, {}};
  ReopenOptions o = Options();
  o.idle_s = 0.5;
  o.backoff_s = 10;
  o.backoff_max_s = 20;
  ReopeningSource source(std::make_unique<ScriptedSource>(&time, "e"), opener.Opener(), o, time.Clock());
  for (int i = 0; i < 200; ++i) ASSERT_EQ(source.Next().status, SourceResult::Status::kIdle);
  for (const int64_t s : time.sleeps) EXPECT_LE(s, kSecond / 2);
  // 10 s, then 20 s, 20 s, ... between attempts: 100 s of sleeps holds 1 + 4 attempts and a bit.
  ASSERT_GE(opener.calls.size(), 2u);
  EXPECT_EQ(opener.calls[1] - opener.calls[0], 20 * kSecond);
  EXPECT_TRUE(source.health().reopening);
  EXPECT_EQ(source.health().reopens, 0u);
  EXPECT_EQ(source.health().error, "no such device");
}

}  // namespace
}  // namespace birdseye::node
