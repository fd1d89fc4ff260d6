#include "tests/shell.h"

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace birdseye::testing_util {

Outcome Shell(const std::string& command) {
  Outcome o;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return o;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) o.output.append(buf, n);
  const int raw = pclose(pipe);
  o.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  return o;
}

std::string Bin(const std::string& sub, const std::string& name) {
  const char* dir = std::getenv("BIRDSEYE_BUILD_DIR");
  return (std::filesystem::path(dir ? dir : "build") / sub / name).string();
}

std::string FindBin(const std::string& name, std::initializer_list<const char*> subs) {
  for (const char* sub : subs) {
    const std::string p = Bin(sub, name);
    if (std::filesystem::exists(p)) return p;
  }
  return name;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace birdseye::testing_util
