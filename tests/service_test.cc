// The programs as systemd runs them: sd_notify to a fake NOTIFY_SOCKET (READY=1, WATCHDOG=1 at
// half of WATCHDOG_USEC, STATUS=, STOPPING=1 on SIGTERM), a node whose live source stalls
// stopping its watchdog pings after --stall-timeout, the build's version everywhere it is
// promised (--version, NodeStatus, WorldState, the MCAP header), usage errors exiting 2, and
// stdout carrying only data.
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/record/log_reader.h"
#include "core/util/clock.h"
#include "core/util/process.h"
#include "core/util/version.h"
#include "core/wire/wire.h"
#include "tests/shell.h"

namespace {

namespace fs = std::filesystem;
using birdseye::testing_util::Bin;
using birdseye::testing_util::ReadFile;
using birdseye::testing_util::Shell;
using birdseye::util::MonotonicNs;

// One sd_notify datagram and when it arrived (MonotonicNs).
struct Notice {
  int64_t t_ns = 0;
  std::string text;
};

// A fake systemd notify socket: AF_UNIX SOCK_DGRAM bound in a temp dir, read on a thread.
// Export() points NOTIFY_SOCKET and WATCHDOG_USEC at it for the next child started.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& name) {
    path_ = (fs::path(testing::TempDir()) / ("be_notify_" + name + "_" + std::to_string(getpid()))).string();
    fs::remove(path_);
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    path_.copy(addr.sun_path, sizeof(addr.sun_path) - 1);
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0) << path_ << ": " << std::strerror(errno);
    timeval tv{0, 50'000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    thread_ = std::thread([this] {
      char buf[4096];
      while (!done_) {
        const ssize_t n = recv(fd_, buf, sizeof(buf), 0);
        if (n <= 0) continue;
        std::lock_guard<std::mutex> lock(mutex_);
        notices_.push_back({MonotonicNs(), std::string(buf, static_cast<size_t>(n))});
      }
    });
  }
  ~NotifySocket() {
    done_ = true;
    thread_.join();
    close(fd_);
    fs::remove(path_);
  }
  void Export(int64_t watchdog_usec) const {
    setenv("NOTIFY_SOCKET", path_.c_str(), 1);
    setenv("WATCHDOG_USEC", std::to_string(watchdog_usec).c_str(), 1);
    unsetenv("WATCHDOG_PID");
  }
  static void Unexport() {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
  }
  std::vector<Notice> notices() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return notices_;
  }
  // Notices equal to text (or starting with it, prefix) within [from_ns, to_ns).
  int Count(const std::string& text, int64_t from_ns = 0, int64_t to_ns = INT64_MAX, bool prefix = false) const {
    int n = 0;
    for (const auto& x : notices()) {
      const bool match = prefix ? x.text.rfind(text, 0) == 0 : x.text == text;
      if (match && x.t_ns >= from_ns && x.t_ns < to_ns) ++n;
    }
    return n;
  }
  // When the last notice equal to text arrived; 0 when none did.
  int64_t Last(const std::string& text) const {
    int64_t t = 0;
    for (const auto& x : notices()) {
      if (x.text == text) t = x.t_ns;
    }
    return t;
  }
  // Waits up to timeout for a notice equal to text; true when it came.
  bool WaitFor(const std::string& text, std::chrono::milliseconds timeout) const {
    const int64_t end = MonotonicNs() + timeout.count() * 1'000'000;
    while (MonotonicNs() < end) {
      if (Count(text) > 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  std::string Dump() const {
    std::string s;
    for (const auto& x : notices()) s += x.text + " | ";
    return s;
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::atomic<bool> done_{false};
  mutable std::mutex mutex_;
  std::vector<Notice> notices_;
  std::thread thread_;
};

void SleepS(double s) { std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(s * 1000))); }

// A simulated zone (scene, field, true zone file) shared by the tests.
class Service : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(testing::TempDir()) / "birdseye_service";
    fs::remove_all(dir_);
    const auto sim = Shell(Bin("sim", "birdseye-sim") + " zone --out " + dir_.string() + " --frames 1 --views 1");
    ASSERT_EQ(sim.status, 0) << sim.output;
  }
  static std::string D(const std::string& p) { return (dir_ / p).string(); }
  static fs::path dir_;
};
fs::path Service::dir_;

TEST_F(Service, NodeAndAggregatorNotifyReadyWatchdogStatusAndStopping) {
  NotifySocket agg_socket("aggregator"), node_socket("node");
  const std::string rec = D("rec");
  agg_socket.Export(1'000'000);
  const pid_t agg = birdseye::util::Spawn({Bin("aggregator", "birdseye-aggregator"), "--field", D("field.yaml"), "--listen",
                                           "tcp://127.0.0.1:29555", "--publish", "tcp://127.0.0.1:29556", "--clock",
                                           "tcp://127.0.0.1:29557", "--record", rec},
                                          D("aggregator.log"));
  ASSERT_TRUE(agg_socket.WaitFor("READY=1", std::chrono::seconds(10))) << ReadFile(D("aggregator.log"));
  node_socket.Export(1'000'000);
  const pid_t node = birdseye::util::Spawn({Bin("node", "birdseye-node"), "--zone", D("truth/zone.yaml"), "--field",
                                            D("field.yaml"), "--source", "sim:" + D("scene.yaml") + "?live=1&frames=-1",
                                            "--aggregator", "tcp://127.0.0.1:29555", "--output", "", "--decimate", "2"},
                                           D("node.log"));
  NotifySocket::Unexport();
  ASSERT_TRUE(node_socket.WaitFor("READY=1", std::chrono::seconds(20))) << ReadFile(D("node.log"));
  // Over 3 s: a ping every half of WATCHDOG_USEC (0.5 s) from each, give or take the loops' pace.
  const int64_t t0 = MonotonicNs();
  SleepS(3.0);
  const int64_t t1 = MonotonicNs();
  EXPECT_GE(node_socket.Count("WATCHDOG=1", t0, t1), 4) << node_socket.Dump();
  EXPECT_LE(node_socket.Count("WATCHDOG=1", t0, t1), 7) << "rate-limited to half of WATCHDOG_USEC";
  EXPECT_GE(agg_socket.Count("WATCHDOG=1", t0, t1), 4) << agg_socket.Dump();
  EXPECT_LE(agg_socket.Count("WATCHDOG=1", t0, t1), 7);
  // READY comes before the first ping; STATUS= summaries name fps / robots.
  for (const auto* s : {&node_socket, &agg_socket}) {
    const auto n = s->notices();
    ASSERT_FALSE(n.empty());
    EXPECT_EQ(n.front().text, "READY=1") << "nothing, not even a ping, before READY: " << s->Dump();
    EXPECT_LT(s->Last("READY=1"), t0);
  }
  bool node_fps = false, agg_robots = false;
  for (const auto& x : node_socket.notices()) node_fps |= x.text.rfind("STATUS=", 0) == 0 && x.text.find(" fps, ") != std::string::npos;
  for (const auto& x : agg_socket.notices()) agg_robots |= x.text.rfind("STATUS=", 0) == 0 && x.text.find(" robots, ") != std::string::npos;
  EXPECT_TRUE(node_fps) << node_socket.Dump();
  EXPECT_TRUE(agg_robots) << agg_socket.Dump();
  EXPECT_EQ(node_socket.Count("STOPPING=1"), 0);

  EXPECT_EQ(birdseye::util::Terminate(node, std::chrono::milliseconds(5000)), 0) << "SIGTERM is a clean stop";
  EXPECT_EQ(node_socket.Count("STOPPING=1"), 1) << node_socket.Dump();
  EXPECT_EQ(birdseye::util::Terminate(agg, std::chrono::milliseconds(5000)), 0);
  EXPECT_EQ(agg_socket.Count("STOPPING=1"), 1) << agg_socket.Dump();

  // The build's version in the recording: NodeStatus.version, WorldState.aggregator_version and
  // every segment's MCAP header library.
  const auto segments = birdseye::record::Segments(rec);
  ASSERT_FALSE(segments.empty());
  const auto messages = birdseye::record::ReadTopics(segments, {birdseye::wire::kTopicStatus, birdseye::wire::kTopicWorld});
  int statuses = 0, worlds = 0;
  std::string why;
  for (const auto& m : messages) {
    if (m.topic == birdseye::wire::kTopicStatus) {
      const auto s = birdseye::wire::DecodeNodeStatus(m.data, &why);
      ASSERT_TRUE(s) << why;
      EXPECT_EQ(s->version, birdseye::util::VersionLine("birdseye-node"));
      ++statuses;
    } else {
      const auto w = birdseye::wire::DecodeWorldState(m.data, &why);
      ASSERT_TRUE(w) << why;
      EXPECT_EQ(w->aggregator_version, birdseye::util::VersionLine("birdseye-aggregator"));
      ++worlds;
    }
  }
  EXPECT_GE(statuses, 2);
  EXPECT_GE(worlds, 30);
  for (const auto& seg : segments) {
    // Magic (8 bytes), then the Header record: opcode 0x01, uint64 length, profile and library
    // as uint32-length-prefixed strings (MCAP spec).
    const std::string bytes = ReadFile(seg);
    ASSERT_GT(bytes.size(), 30u);
    ASSERT_EQ(bytes[8], '\x01') << seg;
    uint32_t profile_len = 0, library_len = 0;
    std::memcpy(&profile_len, bytes.data() + 17, 4);
    std::memcpy(&library_len, bytes.data() + 21 + profile_len, 4);
    EXPECT_EQ(bytes.substr(25 + profile_len, library_len), birdseye::util::VersionLine("birdseye-aggregator")) << seg;
  }
}

// Raw 8-bit frames written into a FIFO that a gst: pipeline reads: a live source the test can
// silence without ending it (the FIFO stays open, the pipeline just waits).
class FifoCamera {
 public:
  FifoCamera(const std::string& path, int width, int height) : path_(path), frame_(static_cast<size_t>(width) * height, '\x80') {
    fs::remove(path_);
    EXPECT_EQ(mkfifo(path_.c_str(), 0600), 0);
    fd_ = open(path_.c_str(), O_RDWR);  // O_RDWR: opens without a reader and never sees EOF
    thread_ = std::thread([this] {
      while (!done_) {
        if (!running_) {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
          continue;
        }
        // Blocking writes: the pipe holds less than a frame, so a frame is out once it is read.
        size_t off = 0;
        while (off < frame_.size() && !done_) {
          const ssize_t n = write(fd_, frame_.data() + off, frame_.size() - off);
          if (n <= 0) break;
          off += static_cast<size_t>(n);
        }
        last_frame_ns_ = MonotonicNs();
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }
  ~FifoCamera() {
    done_ = true;
    close(fd_);  // a write blocked on a full pipe fails once no reader is left; the node is gone by now
    thread_.join();
    fs::remove(path_);
  }
  void Run(bool on) { running_ = on; }
  int64_t last_frame_ns() const { return last_frame_ns_; }

 private:
  std::string path_;
  std::string frame_;
  int fd_ = -1;
  std::atomic<bool> done_{false}, running_{true};
  std::atomic<int64_t> last_frame_ns_{0};
  std::thread thread_;
};

TEST_F(Service, StalledLiveSourceStopsTheWatchdogAfterStallTimeout) {
  const std::string fifo = D("camera.fifo");
  FifoCamera camera(fifo, 1280, 720);
  NotifySocket socket("stall");
  socket.Export(1'000'000);
  const double stall_s = 1.5;
  const pid_t node = birdseye::util::Spawn(
      {Bin("node", "birdseye-node"), "--zone", D("truth/zone.yaml"), "--field", D("field.yaml"), "--source",
       "gst:filesrc location=" + fifo + " ! rawvideoparse width=1280 height=720 format=gray8 framerate=10/1 ! videoconvert ! appsink?reopen=0",
       "--output", "", "--decimate", "4", "--stall-timeout", "1.5"},
      D("stall_node.log"));
  NotifySocket::Unexport();
  ASSERT_TRUE(socket.WaitFor("READY=1", std::chrono::seconds(20))) << ReadFile(D("stall_node.log"));
  SleepS(2.5);
  EXPECT_GE(socket.Count("WATCHDOG=1"), 3) << socket.Dump() << ReadFile(D("stall_node.log"));

  // Silence: the pings go on until --stall-timeout has passed, then stop.
  camera.Run(false);
  SleepS(0.3);  // the frame being written completes
  const int64_t silent_from = camera.last_frame_ns();
  SleepS(stall_s + 2.5);
  const int64_t last_ping = socket.Last("WATCHDOG=1");
  const double ping_after_s = (last_ping - silent_from) * 1e-9;
  EXPECT_GT(ping_after_s, stall_s - 0.7) << "the watchdog stays fed while the gap is below the timeout: " << socket.Dump();
  EXPECT_LT(ping_after_s, stall_s + 0.8) << "and unfed after it: " << socket.Dump();
  EXPECT_EQ(socket.Count("WATCHDOG=1", silent_from + static_cast<int64_t>((stall_s + 0.8) * 1e9)), 0) << socket.Dump();
  EXPECT_EQ(socket.Count("STATUS=stalled", 0, INT64_MAX, true), 1) << socket.Dump();

  // Frames again: pings again.
  const int64_t resumed = MonotonicNs();
  camera.Run(true);
  SleepS(2.0);
  EXPECT_GE(socket.Count("WATCHDOG=1", resumed), 2) << socket.Dump();

  // Stalled again, then SIGTERM: the loop is blocked in the source, the node still stops.
  camera.Run(false);
  SleepS(stall_s + 1.0);
  EXPECT_EQ(birdseye::util::Terminate(node, std::chrono::milliseconds(6000)), 0) << ReadFile(D("stall_node.log"));
  EXPECT_EQ(socket.Count("STOPPING=1"), 1) << socket.Dump();
  const std::string log = ReadFile(D("stall_node.log"));
  size_t warnings = 0;
  for (size_t at = log.find("stalled;"); at != std::string::npos; at = log.find("stalled;", at + 1)) ++warnings;
  EXPECT_EQ(warnings, 2u) << "one warning per stall: " << log;
  EXPECT_NE(log.find("frames again"), std::string::npos) << log;
}

// A live source the node is reopening (reopen=1, the default for camera: and gst:) is an outage
// the node handles and reports (CAMERA_STATE_REOPENING): the watchdog stays fed past
// --stall-timeout, so systemd does not restart a node that is waiting for its camera to return.
TEST_F(Service, ReopeningSourceKeepsTheWatchdogFed) {
  // Five raw frames in a file: the pipeline plays them at 10 fps and ends; the file is gone by
  // then, so every reopen fails and the node keeps reopening with back-off.
  const std::string frames = D("camera_reopen.gray");
  {
    std::ofstream out(frames, std::ios::binary);
    out << std::string(static_cast<size_t>(1280) * 720 * 5, '\x80');
  }
  NotifySocket socket("reopen");
  socket.Export(1'000'000);
  const double stall_s = 1.5;
  const pid_t node = birdseye::util::Spawn(
      {Bin("node", "birdseye-node"), "--zone", D("truth/zone.yaml"), "--field", D("field.yaml"), "--source",
       "gst:filesrc location=" + frames + " ! rawvideoparse width=1280 height=720 format=gray8 framerate=10/1 ! videoconvert ! "
       "appsink?reopen_after=0.5&backoff=0.2&backoff_max=0.4",
       "--output", "", "--decimate", "4", "--stall-timeout", "1.5"},
      D("reopen_node.log"));
  NotifySocket::Unexport();
  ASSERT_TRUE(socket.WaitFor("READY=1", std::chrono::seconds(20))) << ReadFile(D("reopen_node.log"));
  fs::remove(frames);
  const int64_t from = MonotonicNs();
  SleepS(stall_s + 3.5);
  // Pings all through the outage, also in its last seconds, well past the stall timeout.
  EXPECT_GE(socket.Count("WATCHDOG=1", from + static_cast<int64_t>((stall_s + 2.0) * 1e9)), 1) << socket.Dump();
  EXPECT_EQ(socket.Count("STATUS=stalled", 0, INT64_MAX, true), 0) << socket.Dump();
  EXPECT_EQ(birdseye::util::Terminate(node, std::chrono::milliseconds(6000)), 0) << ReadFile(D("reopen_node.log"));
  const std::string log = ReadFile(D("reopen_node.log"));
  EXPECT_EQ(log.find("stalled;"), std::string::npos) << log;
  EXPECT_NE(log.find("reopen"), std::string::npos) << log;
}

// Every program built: --version prints "PROGRAM VERSION (git ...)" and exits 0; an unknown flag
// is a usage error, exit 2, "PROGRAM: error: ...".
TEST(Programs, VersionExitsZeroAndUsageErrorsExitTwo) {
  const std::vector<std::pair<std::string, std::string>> programs = {
      {"node", "birdseye-node"},   {"aggregator", "birdseye-aggregator"}, {"aggregator", "birdseye-belief"},
      {"logtool", "birdseye-log"}, {"calib", "birdseye-calib"},           {"sim", "birdseye-sim"},
      {"demo", "birdseye-demo"},   {"eval", "birdseye-eval"},             {"plan", "birdseye-plan"},
      {"viewer", "birdseye-viewer"}, {"fleet", "birdseye-fleet"},      {"net", "birdseye-keys"}};
  int found = 0;
  for (const auto& [sub, name] : programs) {
    const std::string bin = Bin(sub, name);
    if (!fs::exists(bin)) continue;  // not part of this build's role (e.g. no viewer on a Pi)
    ++found;
    const auto v = Shell(bin + " --version");
    EXPECT_EQ(v.status, 0) << name << ": " << v.output;
    EXPECT_EQ(v.output, birdseye::util::VersionLine(name) + "\n") << name;
    const auto bad = Shell(bin + " --no-such-flag");
    EXPECT_EQ(bad.status, 2) << name << ": " << bad.output;
    EXPECT_EQ(bad.output.rfind(name + ": error: ", 0), 0u) << name << ": " << bad.output;
  }
  EXPECT_GE(found, 2) << "at least the node and the aggregator";
  EXPECT_TRUE(fs::exists(Bin("node", "birdseye-node")));
  EXPECT_TRUE(fs::exists(Bin("aggregator", "birdseye-aggregator")));
}

// With --output jsonl:- every stdout line is JSON, whatever is logged (debug level) and whatever
// the capture libraries print: logs go to stderr.
TEST_F(Service, NodeStdoutCarriesOnlyJsonLines) {
  const std::string out = D("stdout.jsonl");
  const auto r = Shell("{ " + Bin("node", "birdseye-node") + " --zone " + D("truth/zone.yaml") + " --field " + D("field.yaml") +
                       " --source 'gst:videotestsrc num-buffers=4 ! video/x-raw,width=1280,height=720,format=GRAY8 ! "
                       "videoconvert ! appsink?reopen=0' --output jsonl:- --log-level debug --decimate 4 > " + out + "; }");
  ASSERT_EQ(r.status, 4) << "a live source that ends is a failure (exit 4): " << r.output;
  EXPECT_NE(r.output.find("birdseye-node"), std::string::npos) << "the log went to stderr: " << r.output;
  std::ifstream in(out);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    ++lines;
    EXPECT_TRUE(nlohmann::json::accept(line)) << line;
  }
  EXPECT_GE(lines, 1);
}

}  // namespace
