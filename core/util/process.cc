#include "core/util/process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace birdseye::util {
namespace {

int StatusOf(int raw) { return WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? 128 + WTERMSIG(raw) : raw; }

}  // namespace

pid_t Spawn(const std::vector<std::string>& args, const std::string& log_path, LogMode log_mode) {
  if (args.empty() || args[0].empty()) throw std::runtime_error("cannot start a process: no program given");
  const std::string& program = args[0];
  // posix_spawn reports a failed exec too, but checking first gives the plainer message.
  if (access(program.c_str(), X_OK) != 0) {
    throw std::runtime_error("cannot start " + program + ": " + std::strerror(errno));
  }
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const int flags = O_WRONLY | O_CREAT | (log_mode == LogMode::kAppend ? O_APPEND : O_TRUNC);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(), flags, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) {
    throw std::runtime_error("cannot start " + program + " (log " + log_path + "): " + std::strerror(error));
  }
  return pid;
}

std::optional<int> WaitFor(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    int raw = 0;
    const pid_t r = waitpid(pid, &raw, WNOHANG);
    if (r == pid) return StatusOf(raw);
    if (r < 0 && errno != EINTR) {
      throw std::runtime_error("cannot wait for process " + std::to_string(pid) + ": " + std::strerror(errno));
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(std::chrono::milliseconds(5), deadline - now));
  }
}

int Wait(pid_t pid) {
  while (true) {
    int raw = 0;
    const pid_t r = waitpid(pid, &raw, 0);
    if (r == pid) return StatusOf(raw);
    if (r < 0 && errno != EINTR) {
      throw std::runtime_error("cannot wait for process " + std::to_string(pid) + ": " + std::strerror(errno));
    }
  }
}

int Terminate(pid_t pid, std::chrono::milliseconds grace) {
  if (const auto done = WaitFor(pid, std::chrono::milliseconds(0))) return *done;
  kill(pid, SIGTERM);
  if (const auto done = WaitFor(pid, grace)) return *done;
  kill(pid, SIGKILL);
  return Wait(pid);
}

}  // namespace birdseye::util
