#include "core/util/logging.h"
#include "core/util/journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;
using birdseye::util::InitLogging;

// Runs log() with stderr redirected to a fresh temp file; journal: JOURNAL_STREAM names that
// file's device:inode (as systemd sets it for StandardError=journal), else a different inode.
// Returns what was written.
template <typename Log>
std::string CaptureStderr(bool journal, Log log) {
  const fs::path path = fs::path(testing::TempDir()) / ("stderr_" + std::to_string(getpid()) + ".txt");
  fs::remove(path);
  const int file = open(path.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
  EXPECT_GE(file, 0);
  struct stat st {};
  fstat(file, &st);
  const std::string stream = std::to_string(st.st_dev) + ":" + std::to_string(journal ? st.st_ino : st.st_ino + 1);
  setenv("JOURNAL_STREAM", stream.c_str(), 1);
  std::fflush(stderr);
  const int saved = dup(2);
  dup2(file, 2);
  close(file);
  InitLogging("debug");
  log();
  spdlog::default_logger()->flush();
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  unsetenv("JOURNAL_STREAM");
  InitLogging("info");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void LogOneOfEach() {
  spdlog::debug("debug line");  // BE_LOG_DEBUG is compiled out below SPDLOG_ACTIVE_LEVEL
  BE_LOG_INFO("info line");
  BE_LOG_WARN("warn line");
  BE_LOG_ERROR("error line {}", 42);
  spdlog::critical("critical line");
}

TEST(Logging, JournalStreamGetsSyslogPrioritiesAndNoTimestamp) {
  const std::string text = CaptureStderr(true, LogOneOfEach);
  EXPECT_EQ(text, "<7>debug line\n<6>info line\n<4>warn line\n<3>error line 42\n<2>critical line\n");
}

TEST(Logging, OtherStderrKeepsTimestampedLines) {
  const std::string text = CaptureStderr(false, LogOneOfEach);
  std::istringstream lines(text);
  std::string line;
  int count = 0;
  const std::regex plain(R"(\[\d\d:\d\d:\d\d\.\d{3}\] \[(debug|info|warning|error|critical)\] (debug|info|warn|error|critical) line( 42)?)");
  while (std::getline(lines, line)) {
    EXPECT_TRUE(std::regex_match(line, plain)) << line;
    EXPECT_EQ(line.find('<'), std::string::npos) << line;
    ++count;
  }
  EXPECT_EQ(count, 5) << text;
}

TEST(Logging, StderrIsJournalOnlyForAMatchingWellFormedStream) {
  unsetenv("JOURNAL_STREAM");
  EXPECT_FALSE(birdseye::util::StderrIsJournal());
  struct stat st {};
  ASSERT_EQ(fstat(2, &st), 0);
  const std::string ours = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  setenv("JOURNAL_STREAM", ours.c_str(), 1);
  EXPECT_TRUE(birdseye::util::StderrIsJournal());
  setenv("JOURNAL_STREAM", (ours + "x").c_str(), 1);
  EXPECT_FALSE(birdseye::util::StderrIsJournal()) << "trailing garbage";
  setenv("JOURNAL_STREAM", "garbage", 1);
  EXPECT_FALSE(birdseye::util::StderrIsJournal());
  unsetenv("JOURNAL_STREAM");
}

TEST(Logging, StartUpErrorLinesCarryTheErrPriorityOnlyUnderTheJournal) {
  EXPECT_EQ(birdseye::util::ErrorLine("birdseye-node", "--zone: x", true), "<3>birdseye-node: error: --zone: x\n");
  EXPECT_EQ(birdseye::util::ErrorLine("birdseye-node", "--zone: x", false), "birdseye-node: error: --zone: x\n");
  EXPECT_EQ(CaptureStderr(true, [] { birdseye::util::PrintError("birdseye-aggregator", "--field is required"); }),
            "<3>birdseye-aggregator: error: --field is required\n");
  EXPECT_EQ(CaptureStderr(false, [] { birdseye::util::PrintError("birdseye-aggregator", "--field is required"); }),
            "birdseye-aggregator: error: --field is required\n");
}

TEST(Logging, PrioritiesFollowSdDaemonLevels) {
  using birdseye::util::SyslogPriority;
  namespace lv = spdlog::level;
  EXPECT_EQ(SyslogPriority(lv::trace), 7);
  EXPECT_EQ(SyslogPriority(lv::debug), 7);
  EXPECT_EQ(SyslogPriority(lv::info), 6);
  EXPECT_EQ(SyslogPriority(lv::warn), 4);
  EXPECT_EQ(SyslogPriority(lv::err), 3);
  EXPECT_EQ(SyslogPriority(lv::critical), 2);
}

TEST(Logging, UnknownLevelIsRejectedWithTheAcceptedNames) {
  try {
    InitLogging("loud");
    FAIL() << "accepted 'loud'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trace, debug, info, warn, error, off"), std::string::npos);
  }
}

}  // namespace
