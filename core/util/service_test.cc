#include "core/util/service.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

using birdseye::util::ServiceNotifier;
using birdseye::util::StallWatch;
using birdseye::util::StallWatchOptions;

// A fake systemd: an AF_UNIX datagram socket in a temp dir, named by NOTIFY_SOCKET.
class FakeNotifySocket {
 public:
  FakeNotifySocket() {
    path_ = (std::filesystem::path(testing::TempDir()) / ("notify_" + std::to_string(getpid()))).string();
    std::filesystem::remove(path_);
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    path_.copy(addr.sun_path, sizeof(addr.sun_path) - 1);
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0) << path_;
    timeval tv{0, 200'000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    setenv("NOTIFY_SOCKET", path_.c_str(), 1);
  }
  ~FakeNotifySocket() {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
    unsetenv("WATCHDOG_PID");
    close(fd_);
    std::filesystem::remove(path_);
  }
  // Every datagram waiting (each one sd_notify call), oldest first.
  std::vector<std::string> Drain() {
    std::vector<std::string> out;
    char buf[4096];
    ssize_t n;
    while ((n = recv(fd_, buf, sizeof(buf), 0)) > 0) out.emplace_back(buf, static_cast<size_t>(n));
    return out;
  }

 private:
  std::string path_;
  int fd_ = -1;
};

TEST(ServiceNotifier, SilentWithoutNotifySocket) {
  unsetenv("NOTIFY_SOCKET");
  setenv("WATCHDOG_USEC", "1000000", 1);
  ServiceNotifier n;
  EXPECT_FALSE(n.enabled());
  EXPECT_FALSE(n.WatchdogEnabled());
  EXPECT_FALSE(n.Watchdog(0));
  n.Ready();  // no socket: nothing to fail
  unsetenv("WATCHDOG_USEC");
}

TEST(ServiceNotifier, SendsReadyStatusStoppingAsDatagrams) {
  FakeNotifySocket fake;
  ServiceNotifier n;
  EXPECT_TRUE(n.enabled());
  EXPECT_FALSE(n.WatchdogEnabled()) << "no WATCHDOG_USEC";
  n.Ready();
  n.Status("12.0 fps\n340 frames");
  n.Stopping();
  EXPECT_EQ(fake.Drain(), (std::vector<std::string>{"READY=1", "STATUS=12.0 fps 340 frames", "STOPPING=1"}));
}

TEST(ServiceNotifier, WatchdogPingsAtMostEveryHalfInterval) {
  FakeNotifySocket fake;
  setenv("WATCHDOG_USEC", "1000000", 1);
  setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  ServiceNotifier n;
  ASSERT_TRUE(n.WatchdogEnabled());
  EXPECT_EQ(n.watchdog_interval_ns(), 500'000'000);
  const int64_t t0 = 7'000'000'000;
  EXPECT_TRUE(n.Watchdog(t0));
  EXPECT_FALSE(n.Watchdog(t0 + 100'000'000));
  EXPECT_FALSE(n.Watchdog(t0 + 499'999'999));
  EXPECT_TRUE(n.Watchdog(t0 + 500'000'000));
  EXPECT_FALSE(n.Watchdog(t0 + 900'000'000));
  EXPECT_TRUE(n.Watchdog(t0 + 1'000'000'000));
  EXPECT_EQ(n.watchdog_pings(), 3u);
  EXPECT_EQ(fake.Drain(), (std::vector<std::string>{"WATCHDOG=1", "WATCHDOG=1", "WATCHDOG=1"}));
}

TEST(ServiceNotifier, WatchdogForAnotherPidIsNotOurs) {
  FakeNotifySocket fake;
  setenv("WATCHDOG_USEC", "1000000", 1);
  setenv("WATCHDOG_PID", std::to_string(getpid() + 1).c_str(), 1);
  ServiceNotifier n;
  EXPECT_TRUE(n.enabled());
  EXPECT_FALSE(n.WatchdogEnabled()) << "a child that inherited its parent's watchdog does not ping";
  EXPECT_FALSE(n.Watchdog(0));
  EXPECT_TRUE(fake.Drain().empty());
}

TEST(StallWatch, StallsAfterTimeoutWarnsOnceAndRecoversOnFrame) {
  StallWatchOptions o;
  o.stall_timeout_s = 2;
  StallWatch w(o);
  const int64_t s = 1'000'000'000;
  w.Start(10 * s);
  EXPECT_EQ(w.Tick(11 * s), StallWatch::State::kHealthy) << "the first frame is due within the timeout";
  EXPECT_EQ(w.Tick(12 * s), StallWatch::State::kHealthy) << "exactly the timeout is not yet a stall";
  EXPECT_EQ(w.Tick(12 * s + 1), StallWatch::State::kStalledNow);
  EXPECT_EQ(w.Tick(13 * s), StallWatch::State::kStalled);
  EXPECT_EQ(w.silent_ns(13 * s), 3 * s);
  EXPECT_TRUE(w.Frame(14 * s)) << "this frame ends the stall";
  EXPECT_EQ(w.Tick(15 * s), StallWatch::State::kHealthy);
  EXPECT_FALSE(w.Frame(15 * s));
  EXPECT_EQ(w.Tick(17 * s), StallWatch::State::kHealthy);
  EXPECT_EQ(w.Tick(18 * s), StallWatch::State::kStalledNow) << "a second stall is reported again";
}

TEST(StallWatch, CheckNamesTheOptionAndRange) {
  std::string why;
  StallWatchOptions o;
  EXPECT_TRUE(o.Check(&why));
  EXPECT_EQ(o.stall_timeout_s, 10);
  o.stall_timeout_s = 0.05;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "--stall-timeout: expected 0.1..3600 s, got 0.05");
  o.stall_timeout_s = 4000;
  EXPECT_FALSE(o.Check(&why));
  o.stall_timeout_s = std::nan("");
  EXPECT_FALSE(o.Check(&why));
}

TEST(StopSignals, SigtermSetsTheFlag) {
  birdseye::util::InstallStopSignals();
  EXPECT_FALSE(birdseye::util::StopRequested());
  raise(SIGTERM);
  EXPECT_TRUE(birdseye::util::StopRequested());
  birdseye::util::StopFlag()->store(false);
}

}  // namespace
