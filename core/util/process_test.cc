#include "core/util/process.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <stdexcept>

#include <gtest/gtest.h>

namespace birdseye::util {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

std::string Log(const std::string& name) { return (fs::path(testing::TempDir()) / ("process_test_" + name + ".log")).string(); }

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(Spawn, ExitStatusComesBack) {
  const pid_t pid = Spawn({"/bin/sh", "-c", "exit 3"}, Log("exit3"));
  EXPECT_EQ(WaitFor(pid, milliseconds(5000)), 3);
}

TEST(Spawn, StdoutAndStderrGoToTheLog) {
  const std::string log = Log("output");
  EXPECT_EQ(Wait(Spawn({"/bin/sh", "-c", "echo out; echo err >&2"}, log)), 0);
  EXPECT_EQ(ReadAll(log), "out\nerr\n");
  // Truncated by default, appended when asked.
  EXPECT_EQ(Wait(Spawn({"/bin/sh", "-c", "echo second"}, log)), 0);
  EXPECT_EQ(ReadAll(log), "second\n");
  EXPECT_EQ(Wait(Spawn({"/bin/sh", "-c", "echo third"}, log, LogMode::kAppend)), 0);
  EXPECT_EQ(ReadAll(log), "second\nthird\n");
}

TEST(Spawn, MissingProgramIsAClearErrorNotAHang) {
  const auto start = std::chrono::steady_clock::now();
  try {
    Spawn({"/nonexistent/birdseye-nothing", "--flag"}, Log("missing"));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/birdseye-nothing"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
  EXPECT_LT(SecondsSince(start), 1.0);
  EXPECT_THROW(Spawn({}, Log("empty")), std::runtime_error);
}

TEST(Spawn, UnwritableLogIsAClearError) {
  try {
    Spawn({"/bin/true"}, "/nonexistent/folder/x.log");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/folder/x.log"), std::string::npos) << e.what();
  }
}

TEST(WaitFor, RunningProcessTimesOutThenIsStillThere) {
  const pid_t pid = Spawn({"/bin/sh", "-c", "sleep 0.6; exit 4"}, Log("slow"));
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(WaitFor(pid, milliseconds(200)), std::nullopt);
  EXPECT_GE(SecondsSince(start), 0.2);
  EXPECT_LT(SecondsSince(start), 0.5);
  EXPECT_EQ(WaitFor(pid, milliseconds(5000)), 4) << "not reaped by the timed-out wait";
}

TEST(WaitFor, NotAChildIsAnError) { EXPECT_THROW(WaitFor(1, milliseconds(0)), std::runtime_error); }

TEST(Terminate, StopsAProcessThatHonoursSigterm) {
  const pid_t pid = Spawn({"/bin/sh", "-c", "exec sleep 30"}, Log("term"));
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(Terminate(pid, milliseconds(3000)), 128 + 15);
  EXPECT_LT(SecondsSince(start), 1.0);
}

TEST(Terminate, KillsASleeperThatIgnoresSigtermAfterTheGrace) {
  // The ignored SIGTERM is inherited through exec: only SIGKILL ends the sleep.
  const pid_t pid = Spawn({"/bin/sh", "-c", "trap '' TERM; exec sleep 30"}, Log("ignore"));
  std::this_thread::sleep_for(milliseconds(200));  // let the shell set the trap before the signal
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(Terminate(pid, milliseconds(400)), 128 + 9);
  EXPECT_GE(SecondsSince(start), 0.4);
  EXPECT_LT(SecondsSince(start), 2.0);
}

TEST(Terminate, AProcessThatAlreadyEndedKeepsItsStatus) {
  const pid_t pid = Spawn({"/bin/sh", "-c", "exit 5"}, Log("ended"));
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_EQ(Terminate(pid, milliseconds(1000)), 5);
}

}  // namespace
}  // namespace birdseye::util
