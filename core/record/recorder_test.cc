#include "core/record/recorder.h"

#include <fcntl.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "core/record/log_reader.h"
#include "core/record/mcap.h"

namespace birdseye::record {
namespace {

namespace fs = std::filesystem;

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / name;
  fs::remove_all(dir);
  return dir.string();
}

// A wall clock that reads 2026-12-15 05:00:00.250 UTC plus step_ns more at every call.
std::function<int64_t()> SteppingClock(int64_t step_ns) {
  auto t = std::make_shared<int64_t>(1'797'310'800'250'000'000 - step_ns);
  return [t, step_ns] { return *t += step_ns; };
}

// The files of dir (names only), sorted.
std::vector<std::string> Files(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}
std::string Name(const std::string& path) { return fs::path(path).filename().string(); }

// 10 ms messages from log time 5 s on, seconds s long, on one channel ("/a"); returns its handle.
void WriteSeconds(Recorder* r, int channel, int first_message, int messages) {
  for (int i = first_message; i < first_message + messages; ++i) {
    r->Write(channel, 5'000'000'000 + int64_t{i} * 10'000'000, 0, std::string(200, static_cast<char>('a' + i % 26)));
  }
}

TEST(Recorder, TwoRecordersOnOneFolderInTheSameMillisecondKeepBothRecordings) {
  // Two aggregators started together on one folder (or a restart within a millisecond) get the
  // same timestamped name; the second must not truncate the first's file. The clock is fixed, so
  // the names do collide.
  const std::string dir = FreshDir("recorder_same_second");
  RecorderOptions o;
  o.dir = dir;
  Recorder a(o, SteppingClock(0)), b(o, SteppingClock(0));
  std::string why;
  ASSERT_TRUE(a.Start(&why)) << why;
  ASSERT_TRUE(b.Start(&why)) << why;
  const int ca = a.AddChannel("t", "s", "protobuf", "schema-a");
  const int cb = b.AddChannel("t", "s", "protobuf", "schema-b");
  for (int i = 0; i < 5; ++i) a.Write(ca, 1'000'000'000 + i, 1'000'000'000 + i, "a");
  for (int i = 0; i < 3; ++i) b.Write(cb, 2'000'000'000 + i, 2'000'000'000 + i, "b");
  a.Close();
  b.Close();
  ASSERT_EQ(a.segments().size(), 1u);
  ASSERT_EQ(b.segments().size(), 1u);
  EXPECT_EQ(Name(a.segments()[0]), "birdseye_20261215-050000.250_0000.mcap");
  EXPECT_EQ(Name(b.segments()[0]), "birdseye_20261215-050000.250_0000_1.mcap");
  std::multiset<std::string> payloads;
  for (const auto& m : ReadTopics(Segments(dir), {"t"})) payloads.insert(m.data);
  EXPECT_EQ(payloads.count("a"), 5u);
  EXPECT_EQ(payloads.count("b"), 3u);
}

TEST(Recorder, RollsSegmentsEachCompleteWithAllChannels) {
  RecorderOptions o;
  o.dir = FreshDir("segments_test");
  o.segment_seconds = 1.0;
  Recorder r(o);
  std::string why;
  ASSERT_TRUE(r.Start(&why)) << why;
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  const int b = r.AddChannel("/b", "s.B", "protobuf", "B");
  for (int64_t i = 0; i < 350; ++i) r.Write(i % 2 ? a : b, 5'000'000'000 + i * 10'000'000, 0, "m");
  r.Close();
  ASSERT_EQ(r.segments().size(), 4u);  // 3.5 s of log time
  size_t total = 0;
  for (const auto& s : r.segments()) {
    const auto c = ReadMcap(s);
    EXPECT_TRUE(c.complete) << c.error;
    EXPECT_EQ(c.channels.size(), 2u);
    total += c.messages.size();
  }
  EXPECT_EQ(total, 350u);
}

TEST(Recorder, ARestartInTheSameMillisecondDoesNotOverwriteThePreviousRun) {
  const std::string dir = FreshDir("recorder_restart");
  RecorderOptions o;
  o.dir = dir;
  std::string why;
  {
    Recorder first(o, SteppingClock(0));
    ASSERT_TRUE(first.Start(&why)) << why;
    const int c = first.AddChannel("t", "s", "protobuf", "x");
    for (int i = 0; i < 4; ++i) first.Write(c, 1'000'000'000 + i, 0, "first");
  }
  Recorder second(o, SteppingClock(0));
  ASSERT_TRUE(second.Start(&why)) << why;
  const int c = second.AddChannel("t", "s", "protobuf", "x");
  second.Write(c, 3'000'000'000, 0, "second");
  second.Close();
  EXPECT_EQ(Files(dir), (std::vector<std::string>{"birdseye_20261215-050000.250_0000.mcap",
                                                  "birdseye_20261215-050000.250_0000_1.mcap"}));
  const auto first = ReadMcap(dir + "/birdseye_20261215-050000.250_0000.mcap");
  EXPECT_TRUE(first.complete) << first.error;
  ASSERT_EQ(first.messages.size(), 4u);
  EXPECT_EQ(first.messages[0].data, "first");
}

TEST(Recorder, KeepThreeLeavesExactlyTheNewestThreeAndForeignFiles) {
  const std::string dir = FreshDir("recorder_keep");
  fs::create_directories(dir);
  // Not ours: other names, another prefix, a near miss of the pattern. Ours: an earlier run's
  // segment, the oldest of all, which retention counts and deletes.
  const std::vector<std::string> foreign = {"notes.txt", "other_20200101-000000.000_0000.mcap",
                                            "birdseye_20200101-000000.000_0000.mcap.bak",
                                            "birdseye_20200101-000000.00_0000.mcap", "birdseyes_20200101-000000.000_0000.mcap",
                                            "birdseye_20200101-000000.000_000.mcap"};
  for (const auto& f : foreign) std::ofstream(dir + "/" + f) << "keep me";
  std::ofstream(dir + "/birdseye_20200101-000000.000_0000.mcap") << "an earlier run";
  RecorderOptions o;
  o.dir = dir;
  o.segment_seconds = 1;
  o.keep = 3;
  o.mcap.chunk_seconds = 0.1;
  Recorder r(o, SteppingClock(1'000'000'000));
  std::string why;
  ASSERT_TRUE(r.Start(&why)) << why;
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  WriteSeconds(&r, a, 0, 1000);  // log times 5.00 .. 14.99 s: ten 1 s segments
  ASSERT_EQ(r.segments().size(), 10u);
  // While the tenth is open: exactly the newest three of ours, the open one among them.
  std::vector<std::string> expected = foreign;
  for (size_t i = 7; i < 10; ++i) expected.push_back(Name(r.segments()[i]));
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(Files(dir), expected);
  EXPECT_EQ(r.deleted_segments(), 8u);  // the earlier run's and this run's first seven
  for (const auto& f : foreign) {
    std::ifstream in(dir + "/" + f);
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "keep me") << f;
  }
  r.Close();
  // The open segment was never touched: complete, with its second of messages.
  const auto last = ReadMcap(r.segments().back());
  EXPECT_TRUE(last.complete) << last.error;
  ASSERT_EQ(last.messages.size(), 100u);
  EXPECT_EQ(last.messages.front().log_time_ns, 14'000'000'000u);
  EXPECT_EQ(last.messages.back().log_time_ns, 14'990'000'000u);
}

TEST(Recorder, MaxBytesKeepsTheTotalUnderTheLimitPlusOneSegment) {
  const std::string dir = FreshDir("recorder_max_bytes");
  RecorderOptions o;
  o.dir = dir;
  o.segment_seconds = 1;
  o.mcap.chunk_seconds = 0.1;
  o.mcap.compression = Compression::kNone;  // ~23 kB a segment: 100 messages of 200 bytes + framing
  o.max_bytes = 60'000;
  Recorder r(o, SteppingClock(1'000'000'000));
  std::string why;
  ASSERT_TRUE(r.Start(&why)) << why;
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  uint64_t largest_segment = 0, most = 0;
  for (int i = 0; i < 1000; ++i) {
    WriteSeconds(&r, a, i, 1);
    uint64_t total = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
      total += e.file_size();
      largest_segment = std::max<uint64_t>(largest_segment, e.file_size());
    }
    most = std::max(most, total);
  }
  r.Close();
  EXPECT_GT(largest_segment, 20'000u);
  EXPECT_LE(most, o.max_bytes + largest_segment);
  EXPECT_GT(most, o.max_bytes / 2);  // it did record up to about the limit
  // What remains is the newest segments, this run's last among them.
  const auto files = Files(dir);
  ASSERT_GE(files.size(), 2u);
  ASSERT_LE(files.size(), 4u);
  EXPECT_EQ(r.deleted_segments(), 10u - files.size());
  for (size_t i = 0; i < files.size(); ++i) EXPECT_EQ(files[i], Name(r.segments()[10 - files.size() + i]));
}

TEST(Recorder, RetentionLeavesASegmentAnotherRecorderHasOpen) {
  // Two recorders on one folder and prefix (a misconfiguration, but not a data loss): the second's
  // --keep 1 sees the first's open segment as closed, and must leave it.
  const std::string dir = FreshDir("recorder_shared_prefix");
  RecorderOptions o;
  o.dir = dir;
  Recorder a(o, SteppingClock(1'000'000'000));
  std::string why;
  ASSERT_TRUE(a.Start(&why)) << why;
  const int ca = a.AddChannel("t", "s", "protobuf", "x");
  a.Write(ca, 1'000'000'000, 0, "a");
  o.keep = 1;
  Recorder b(o, SteppingClock(1'000'000'000));
  ASSERT_TRUE(b.Start(&why)) << why;
  EXPECT_TRUE(fs::exists(a.segments()[0]));
  EXPECT_EQ(b.deleted_segments(), 0u);
  a.Write(ca, 1'100'000'000, 0, "a");
  a.Close();
  const auto read = ReadMcap(a.segments()[0]);
  EXPECT_TRUE(read.complete) << read.error;
  EXPECT_EQ(read.messages.size(), 2u);
}

// A disk that takes `free_bytes` more bytes, then fails every write with ENOSPC (a short write
// first when a write straddles the limit), as a full filesystem does.
struct FakeDisk {
  uint64_t free_bytes = 0;
  uint64_t failed_writes = 0;
  std::function<long(int, const char*, size_t)> Hook() {
    return [this](int fd, const char* data, size_t size) -> long {
      if (free_bytes == 0) {
        ++failed_writes;
        errno = ENOSPC;
        return -1;
      }
      const size_t n = std::min<uint64_t>(size, free_bytes);
      const long written = ::write(fd, data, n);
      if (written > 0) free_bytes -= static_cast<uint64_t>(written);
      return written;
    };
  }
};

// A manual monotonic clock.
struct ManualClock {
  std::shared_ptr<int64_t> now = std::make_shared<int64_t>(1'000'000'000);
  std::function<int64_t()> Fn() const {
    return [t = now] { return *t; };
  }
  void Advance(double seconds) { *now += static_cast<int64_t>(seconds * 1e9); }
};

TEST(Recorder, ALiveRecorderRollsByItsClockNeverByMessageStamps) {
  // 200 messages stamped a minute apart (a forged or confused sender) within 2 s of the
  // recorder's clock: one segment; then the clock passes segment_seconds: a second one.
  RecorderOptions o;
  o.dir = FreshDir("recorder_segment_clock");
  o.segment_seconds = 10;
  o.segment_clock = SegmentClock::kMonotonic;
  ManualClock mono;
  Recorder r(o, SteppingClock(1'000'000), mono.Fn());
  std::string why;
  ASSERT_TRUE(r.Start(&why)) << why;
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  for (int i = 0; i < 200; ++i) {
    r.Write(a, 5'000'000'000 + int64_t{i} * 60'000'000'000, 0, "m");
    mono.Advance(0.01);
  }
  EXPECT_EQ(r.segments().size(), 1u);
  mono.Advance(10.0);
  r.Write(a, 5'000'000'000, 0, "m");  // a stamp back in time changes nothing either
  r.Close();
  ASSERT_EQ(r.segments().size(), 2u);
  EXPECT_EQ(ReadMcap(r.segments()[0]).messages.size(), 200u);
  EXPECT_EQ(ReadMcap(r.segments()[1]).messages.size(), 1u);
  // The same messages by log time (a replay): a segment per 10 s of stamps.
  RecorderOptions by_log = o;
  by_log.dir = FreshDir("recorder_segment_log_time");
  by_log.segment_clock = SegmentClock::kLogTime;
  Recorder replay(by_log, SteppingClock(1'000'000), mono.Fn());
  ASSERT_TRUE(replay.Start(&why)) << why;
  const int b = replay.AddChannel("/a", "s.A", "protobuf", "A");
  for (int i = 0; i < 20; ++i) replay.Write(b, 5'000'000'000 + int64_t{i} * 60'000'000'000, 0, "m");
  replay.Close();
  EXPECT_EQ(replay.segments().size(), 20u);
}

// Message i: its index as 8 digits, padded to 200 bytes; log time 5 s + i * 10 ms.
std::string Payload(int i) {
  char head[16];
  std::snprintf(head, sizeof head, "%08d", i);
  return std::string(head) + std::string(192, 'x');
}
void WriteIndexed(Recorder* r, int channel, int from, int to) {
  for (int i = from; i < to; ++i) r->Write(channel, 5'000'000'000 + int64_t{i} * 10'000'000, 0, Payload(i));
}
// The indexes of the messages in every segment of dir, in log-time order; every segment must
// read without damage (a broken one may lack its footer).
std::vector<int> RecordedIndexes(const std::string& dir, size_t* incomplete = nullptr) {
  LogReadStats stats;
  std::vector<int> out;
  for (const auto& m : ReadTopics(Segments(dir), {"/a"}, &stats)) out.push_back(std::stoi(m.data.substr(0, 8)));
  EXPECT_EQ(stats.damaged_chunks, 0u);
  if (incomplete) *incomplete = stats.incomplete_segments;
  return out;
}
std::vector<int> Range(int from, int to) {
  std::vector<int> v;
  for (int i = from; i < to; ++i) v.push_back(i);
  return v;
}

TEST(RecorderOutage, AFullDiskIsBufferedThenWrittenInOrderWithExactCounts) {
  const std::string dir = FreshDir("recorder_full_disk");
  FakeDisk disk;
  disk.free_bytes = 30'000;  // the first segment's header and about 120 messages
  ManualClock mono;
  RecorderOptions o;
  o.dir = dir;
  o.segment_seconds = 100;
  o.mcap.chunk_seconds = 0.1;  // a chunk of 10 messages
  o.mcap.compression = Compression::kNone;
  o.mcap.write_fn = disk.Hook();
  Recorder r(o, SteppingClock(1'000'000'000), mono.Fn());
  std::string why;
  ASSERT_TRUE(r.Start(&why)) << why;
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  WriteIndexed(&r, a, 0, 200);  // the disk fills on the way
  RecorderFaults f = r.faults();
  EXPECT_TRUE(f.in_outage);
  EXPECT_EQ(f.write_errors, 1u);
  EXPECT_EQ(f.outages, 1u);
  EXPECT_EQ(f.dropped_messages, 0u);
  EXPECT_EQ(f.buffered_messages + r.messages(), 200u);  // what is not in the file waits
  EXPECT_GT(f.buffered_messages, 60u);
  // Retries at +1 s and +3 s (1 s, then 2 s back-off) find the disk still full; each leaves no file.
  for (int k = 0; k < 40; ++k) {
    mono.Advance(0.1);
    WriteIndexed(&r, a, 200 + k, 201 + k);
  }
  EXPECT_EQ(r.faults().write_errors, 3u);
  EXPECT_EQ(Files(dir).size(), 1u);  // only the broken segment
  // Space again (old files deleted): the next retry, 4 s after the second, writes the buffer out.
  disk.free_bytes = 10'000'000;
  mono.Advance(3.0);  // t = +7 s: due
  WriteIndexed(&r, a, 240, 300);
  f = r.faults();
  EXPECT_FALSE(f.in_outage);
  EXPECT_EQ(f.write_errors, 3u);
  EXPECT_EQ(f.dropped_messages, 0u);
  EXPECT_EQ(f.buffered_messages, 0u);
  EXPECT_NEAR(f.outage_seconds, 7.0, 0.15);  // began during the first 200 messages (no clock advance then)
  r.Close();
  EXPECT_EQ(r.messages(), 300u);
  EXPECT_EQ(r.segments().size(), 2u);
  EXPECT_EQ(Files(dir).size(), 2u);
  size_t incomplete = 0;
  EXPECT_EQ(RecordedIndexes(dir, &incomplete), Range(0, 300));  // each once, in order
  EXPECT_EQ(incomplete, 1u);  // the broken one, cut at its last whole record
  const auto second = ReadMcap(r.segments()[1]);
  EXPECT_TRUE(second.complete) << second.error;
}

TEST(RecorderOutage, MessagesBeyondTheBufferAreDroppedAndCounted) {
  const std::string dir = FreshDir("recorder_buffer_full");
  FakeDisk disk;
  disk.free_bytes = 20'000;
  ManualClock mono;
  RecorderOptions o;
  o.dir = dir;
  o.mcap.chunk_seconds = 0.1;
  o.mcap.compression = Compression::kNone;
  o.mcap.write_fn = disk.Hook();
  o.buffer_bytes = 10'000;  // 50 messages of 200 bytes
  Recorder r(o, SteppingClock(1'000'000'000), mono.Fn());
  std::string why;
  ASSERT_TRUE(r.Start(&why)) << why;
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  WriteIndexed(&r, a, 0, 500);
  const uint64_t written_before = r.messages();
  RecorderFaults f = r.faults();
  EXPECT_EQ(f.buffered_messages, 50u);
  EXPECT_EQ(f.dropped_messages, 500u - written_before - 50u);
  disk.free_bytes = 10'000'000;
  mono.Advance(1.0);
  WriteIndexed(&r, a, 500, 510);
  r.Close();
  f = r.faults();
  EXPECT_FALSE(f.in_outage);
  EXPECT_EQ(f.dropped_messages, 500u - written_before - 50u);
  const auto got = RecordedIndexes(dir);
  // The messages before the failure, the 50 oldest held, then the ones after the recovery.
  std::vector<int> expected = Range(0, static_cast<int>(written_before) + 50);
  for (int i = 500; i < 510; ++i) expected.push_back(i);
  EXPECT_EQ(got, expected);
  EXPECT_EQ(got.size() + f.dropped_messages, 510u);
}

TEST(RecorderOutage, MessagesStillHeldAtCloseAreCountedAsDropped) {
  const std::string dir = FreshDir("recorder_close_in_outage");
  FakeDisk disk;
  disk.free_bytes = 5'000;
  ManualClock mono;
  RecorderOptions o;
  o.dir = dir;
  o.mcap.chunk_seconds = 0.1;
  o.mcap.compression = Compression::kNone;
  o.mcap.write_fn = disk.Hook();
  Recorder r(o, SteppingClock(1'000'000'000), mono.Fn());
  std::string why;
  ASSERT_TRUE(r.Start(&why)) << why;
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  WriteIndexed(&r, a, 0, 100);
  const uint64_t written = r.messages();
  mono.Advance(0.5);
  r.Close();  // one last attempt fails
  const RecorderFaults f = r.faults();
  EXPECT_EQ(f.dropped_messages, 100u - written);
  EXPECT_EQ(f.write_errors, 2u);
  EXPECT_NEAR(f.outage_seconds, 0.5, 1e-9);
  EXPECT_EQ(RecordedIndexes(dir), Range(0, static_cast<int>(written)));
}

// A 256 KiB tmpfs mounted on a fresh folder (needs CAP_SYS_ADMIN: false without it, with the
// reason); unmounted when the returned guard goes.
struct Tmpfs {
  std::string path;
  bool mounted = false;
  ~Tmpfs() {
    if (mounted) ::umount2(path.c_str(), MNT_DETACH);
  }
};
std::unique_ptr<Tmpfs> MountTmpfs(const std::string& name, std::string* why) {
  auto t = std::make_unique<Tmpfs>();
  t->path = FreshDir(name);
  fs::create_directories(t->path);
  t->mounted = ::mount("tmpfs", t->path.c_str(), "tmpfs", 0, "size=256k") == 0;
  if (!t->mounted) *why = std::strerror(errno);
  return t;
}
// Fills the filesystem holding dir with DIR/filler until a write fails.
void Fill(const std::string& dir) {
  const int fd = ::open((dir + "/filler").c_str(), O_WRONLY | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  const std::string block(4096, 'f');
  while (::write(fd, block.data(), block.size()) > 0) {
  }
  ::close(fd);
}

// A real full filesystem: a 256 KiB tmpfs (needs CAP_SYS_ADMIN; skipped without it) filled by a
// filler file, which is then deleted.
TEST(RecorderOutage, ARealFullTmpfsRecoversWhenSpaceIsFreed) {
  std::string why;
  const auto tmpfs = MountTmpfs("recorder_tmpfs", &why);
  if (!tmpfs->mounted) GTEST_SKIP() << "cannot mount a tmpfs here: " << why;
  const std::string mount_point = tmpfs->path;
  const std::string dir = mount_point + "/rec";
  ManualClock mono;
  RecorderOptions o;
  o.dir = dir;
  o.mcap.chunk_seconds = 0.1;
  o.mcap.compression = Compression::kNone;
  Recorder r(o, SteppingClock(1'000'000'000), mono.Fn());
  ASSERT_TRUE(r.Start(&why)) << why;
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  WriteIndexed(&r, a, 0, 100);
  Fill(mount_point);  // the rest of the filesystem
  WriteIndexed(&r, a, 100, 300);
  EXPECT_TRUE(r.faults().in_outage);
  mono.Advance(1.0);
  WriteIndexed(&r, a, 300, 310);  // the retry finds it still full
  EXPECT_TRUE(r.faults().in_outage);
  fs::remove(mount_point + "/filler");
  mono.Advance(2.0);
  WriteIndexed(&r, a, 310, 400);
  r.Close();
  const RecorderFaults f = r.faults();
  EXPECT_FALSE(f.in_outage);
  EXPECT_EQ(f.dropped_messages, 0u);
  EXPECT_EQ(f.write_errors, 2u);
  EXPECT_EQ(r.messages(), 400u);
  EXPECT_EQ(RecordedIndexes(dir), Range(0, 400));
  EXPECT_EQ(Files(dir).size(), 2u);
}

TEST(RecorderOutage, AFullDiskAtStartStartsInAnOutageAndRecordsOnceThereIsRoom) {
  std::string why;
  const auto tmpfs = MountTmpfs("recorder_full_at_start", &why);
  if (!tmpfs->mounted) GTEST_SKIP() << "cannot mount a tmpfs here: " << why;
  const std::string dir = tmpfs->path + "/rec";
  fs::create_directories(dir);
  Fill(tmpfs->path);
  ManualClock mono;
  RecorderOptions o;
  o.dir = dir;
  o.mcap.chunk_seconds = 0.1;
  o.mcap.compression = Compression::kNone;
  Recorder r(o, SteppingClock(1'000'000'000), mono.Fn());
  ASSERT_TRUE(r.Start(&why)) << "a full disk is an outage, not an error: " << why;
  RecorderFaults f = r.faults();
  EXPECT_TRUE(f.in_outage);
  EXPECT_EQ(f.outages, 1u);
  EXPECT_EQ(f.write_errors, 1u);
  EXPECT_TRUE(Files(dir).empty()) << "the failed first segment leaves no file";
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  WriteIndexed(&r, a, 0, 100);  // held in the buffer
  EXPECT_TRUE(r.faults().in_outage);
  EXPECT_EQ(r.faults().buffered_messages, 100u);
  mono.Advance(1.0);
  WriteIndexed(&r, a, 100, 110);  // the retry finds it still full
  EXPECT_TRUE(r.faults().in_outage);
  EXPECT_EQ(r.faults().write_errors, 2u);
  fs::remove(tmpfs->path + "/filler");
  mono.Advance(2.0);  // the wait doubled to 2 s
  WriteIndexed(&r, a, 110, 200);
  EXPECT_FALSE(r.faults().in_outage);
  r.Close();
  f = r.faults();
  EXPECT_EQ(f.dropped_messages, 0u);
  EXPECT_EQ(f.outages, 1u);
  EXPECT_NEAR(f.outage_seconds, 3.0, 1e-9);
  EXPECT_EQ(r.messages(), 200u);
  EXPECT_EQ(RecordedIndexes(dir), Range(0, 200)) << "every message, in order, once";
  EXPECT_EQ(Files(dir).size(), 1u);
}

TEST(RecorderOutage, AFullDiskAtStartDeletesEarlierRunsSegmentsPastKeepFirst) {
  std::string why;
  const auto tmpfs = MountTmpfs("recorder_full_keep", &why);
  if (!tmpfs->mounted) GTEST_SKIP() << "cannot mount a tmpfs here: " << why;
  const std::string dir = tmpfs->path + "/rec";
  RecorderOptions o;
  o.dir = dir;
  o.segment_seconds = 1;
  o.mcap.chunk_seconds = 0.1;
  o.mcap.compression = Compression::kNone;
  std::vector<std::string> earlier;
  {
    Recorder first(o, SteppingClock(1'000'000'000));
    ASSERT_TRUE(first.Start(&why)) << why;
    const int a = first.AddChannel("/a", "s.A", "protobuf", "A");
    WriteSeconds(&first, a, 0, 300);  // three segments of about 20 KB
    first.Close();
    earlier = first.segments();
    ASSERT_EQ(earlier.size(), 3u);
  }
  Fill(tmpfs->path);
  o.keep = 2;
  ManualClock mono;
  Recorder second(o, SteppingClock(1'000'000'000), mono.Fn());
  ASSERT_TRUE(second.Start(&why)) << why;
  EXPECT_FALSE(second.faults().in_outage) << "deleting the two oldest made room";
  EXPECT_EQ(second.faults().write_errors, 0u);
  EXPECT_EQ(second.deleted_segments(), 2u);
  EXPECT_FALSE(fs::exists(earlier[0]));
  EXPECT_FALSE(fs::exists(earlier[1]));
  EXPECT_TRUE(fs::exists(earlier[2])) << "the newest earlier segment stays (--keep 2 with the open one)";
  second.Close();
}

TEST(RecorderStart, AFolderThatCannotBeMadeIsAConfigurationError) {
  const std::string base = FreshDir("recorder_not_a_folder");
  fs::create_directories(base);
  std::ofstream(base + "/file") << "x";
  for (const auto& [dir, expect] : std::vector<std::pair<std::string, std::string>>{
           {base + "/file", ": not a folder"}, {base + "/file/rec", ": cannot create the folder: "}}) {
    RecorderOptions o;
    o.dir = dir;
    Recorder r(o);
    std::string why;
    EXPECT_FALSE(r.Start(&why)) << dir;
    EXPECT_EQ(why.find(dir + expect), 0u) << why;
    EXPECT_FALSE(r.faults().in_outage);
  }
}

TEST(RecorderRetention, AClockSetBackDeletesEarlierRunsFirstNeverThisRunsNewest) {
  // A Pi without a real-time clock: the first run's clock said 2026, the second boots in 2020
  // (before NTP), so its segments' names sort before the first run's.
  const std::string dir = FreshDir("recorder_clock_back");
  RecorderOptions o;
  o.dir = dir;
  o.segment_seconds = 1;
  o.mcap.chunk_seconds = 0.1;
  std::vector<std::string> first_run;
  {
    Recorder first(o, SteppingClock(1'000'000'000));
    std::string why;
    ASSERT_TRUE(first.Start(&why)) << why;
    const int a = first.AddChannel("/a", "s.A", "protobuf", "A");
    WriteSeconds(&first, a, 0, 300);  // three segments
    first.Close();
    first_run = first.segments();
    ASSERT_EQ(first_run.size(), 3u);
  }
  o.keep = 4;
  auto t2020 = std::make_shared<int64_t>(1'577'836'800'000'000'000);  // 2020-01-01 00:00:00 UTC
  Recorder second(o, [t2020] { return *t2020 += 1'000'000'000; });
  std::string why;
  ASSERT_TRUE(second.Start(&why)) << why;
  const int a = second.AddChannel("/a", "s.A", "protobuf", "A");
  WriteSeconds(&second, a, 0, 500);  // five segments
  ASSERT_EQ(second.segments().size(), 5u);
  EXPECT_LT(Name(second.segments()[0]), Name(first_run[0]));  // the names do sort first
  // The newest four by when they were written: the second run's last four, the open one among
  // them; name order would have deleted the second run's own instead.
  std::vector<std::string> expected;
  for (size_t i = 1; i < 5; ++i) expected.push_back(Name(second.segments()[i]));
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(Files(dir), expected);
  EXPECT_EQ(second.deleted_segments(), 4u);  // the first run's three, then the second run's first
  second.Close();
  const auto last = ReadMcap(second.segments().back());
  EXPECT_TRUE(last.complete) << last.error;
  EXPECT_EQ(last.messages.size(), 100u);
}

TEST(Recorder, SegmentNamesArePrefixStampIndex) {
  EXPECT_TRUE(IsSegmentName("birdseye_20261215-050000.250_0000.mcap", "birdseye"));
  EXPECT_TRUE(IsSegmentName("birdseye_20261215-050000.250_12345.mcap", "birdseye"));
  EXPECT_TRUE(IsSegmentName("birdseye_20261215-050000.250_0000_12.mcap", "birdseye"));
  EXPECT_TRUE(IsSegmentName("zone.1_20261215-050000.250_0000.mcap", "zone.1"));
  EXPECT_FALSE(IsSegmentName("birdseye_20261215-050000.250_0000_.mcap", "birdseye"));
  EXPECT_FALSE(IsSegmentName("birdseye_20261215-050000.250_0000.mcap.tmp", "birdseye"));
  EXPECT_FALSE(IsSegmentName("birdseye_20261215-050000_0000.mcap", "birdseye"));
  EXPECT_FALSE(IsSegmentName("birdseye_2026121a-050000.250_0000.mcap", "birdseye"));
  EXPECT_FALSE(IsSegmentName("birdseye_20261215-050000.250_0000.mcap", "birds"));
  EXPECT_FALSE(IsSegmentName("x_birdseye_20261215-050000.250_0000.mcap", "birdseye"));
  EXPECT_FALSE(IsSegmentName("birdseye_20261215-050000.250_0000.MCAP", "birdseye"));
}

TEST(RecorderOptions, OutOfRangeFieldsAreNamed) {
  RecorderOptions o;
  std::string why;
  EXPECT_FALSE(o.Check(&why));  // no folder
  EXPECT_NE(why.find("recording folder"), std::string::npos) << why;
  o.dir = "x";
  EXPECT_TRUE(o.Check(&why)) << why;
  o.segment_seconds = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "--segment-seconds: expected > 0 s, got 0");
  o.segment_seconds = 60;
  o.mcap.chunk_seconds = -1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "mcap chunk_seconds: expected > 0 s, got -1");
  o.mcap.chunk_seconds = 0.25;
  o.keep = -1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "--keep: expected >= 0 segments (0: keep all), got -1");
  o.keep = 3;
  o.prefix = "a/b";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("prefix"), std::string::npos) << why;
  o.prefix = "birdseye";
  o.mcap.zstd_level = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "mcap zstd_level: expected 1..19, got 0");
}

}  // namespace
}  // namespace birdseye::record
