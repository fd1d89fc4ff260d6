#pragma once
// Child processes for the tools and tests that run the programs together (birdseye-demo, the
// loopback test): start one with its output in a log file, wait for it with a timeout, stop it
// with a grace period. POSIX only (posix_spawn, waitpid, kill).
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace birdseye::util {

// What Spawn does with an existing log file.
enum class LogMode { kTruncate, kAppend };

// Starts args[0] (a path: PATH is not searched) with arguments args[1..], its stdout and stderr
// both written to log_path, and returns its pid; the caller owns the child and must reap it
// (WaitFor, Wait or Terminate). Throws std::runtime_error naming the program and the reason
// when it cannot start (empty args, no such file, not executable, log file not writable):
// never a pid that exits at once. Thread-safe.
pid_t Spawn(const std::vector<std::string>& args, const std::string& log_path, LogMode log_mode = LogMode::kTruncate);

// Waits up to timeout for child pid to end and reaps it: its exit status, 128 + the signal's
// number when a signal ended it; nullopt when it is still running after timeout (it is then
// not reaped). Throws std::runtime_error when pid is not a child of this process.
std::optional<int> WaitFor(pid_t pid, std::chrono::milliseconds timeout);

// Waits for child pid to end, however long it takes; its status as WaitFor returns it.
int Wait(pid_t pid);

// Asks child pid to stop (SIGTERM), waits up to grace, then kills it (SIGKILL) and reaps it; its
// status as WaitFor returns it (128 + 15 or 128 + 9 when it was stopped, or the exit status it
// had already ended with).
int Terminate(pid_t pid, std::chrono::milliseconds grace);

}  // namespace birdseye::util
