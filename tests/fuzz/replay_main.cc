// The replay driver: runs a fuzz target (its LLVMFuzzerTestOneInput) without libFuzzer, so that
// the targets also build with gcc and run as ctest tests (the CI smoke of tests/fuzz):
//   fuzz_NAME_replay [--mutations N] [--seed S] PATH...
// PATH is a corpus file or a folder of them (not recursive). Each file runs as it is, then N
// (default 500) deterministic mutations of it (seeded; bit flips, byte values 0/255/0x7f/0x80,
// inserted, deleted and duplicated runs, truncation, splices with another corpus file). A crash
// or sanitizer finding aborts the process (so the test fails); the last input is written to
// replay-crash-NAME first so that it can be replayed. Prints the inputs, executions and time.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace {

namespace fs = std::filesystem;

std::string g_current;  // the input being run, written out when it crashes
std::string g_name = "input";

void OnCrash(int sig) {
  const std::string path = "replay-crash-" + g_name;
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(g_current.data(), 1, g_current.size(), f);
    std::fclose(f);
  }
  std::fprintf(stderr, "replay: signal %d on an input derived from %s (written to %s)\n", sig, g_name.c_str(), path.c_str());
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Run(const std::string& bytes) {
  g_current = bytes;
  LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

// One mutation of seed (other: another corpus input for splices).
std::string Mutate(const std::string& seed, const std::string& other, std::mt19937_64* rng) {
  std::string s = seed;
  auto pick = [&](size_t n) { return n == 0 ? size_t{0} : static_cast<size_t>((*rng)() % n); };
  const int edits = 1 + static_cast<int>(pick(4));
  for (int e = 0; e < edits; ++e) {
    switch (pick(7)) {
      case 0:  // flip one bit
        if (!s.empty()) s[pick(s.size())] ^= static_cast<char>(1u << pick(8));
        break;
      case 1: {  // an interesting byte value
        static const char kValues[] = {'\0', '\xff', '\x7f', '\x80', '-', '9', ':', '\n'};
        if (!s.empty()) s[pick(s.size())] = kValues[pick(sizeof(kValues))];
        break;
      }
      case 2: {  // insert random bytes
        std::string run(1 + pick(8), '\0');
        for (auto& c : run) c = static_cast<char>(pick(256));
        s.insert(pick(s.size() + 1), run);
        break;
      }
      case 3:  // delete a run
        if (!s.empty()) {
          const size_t at = pick(s.size());
          s.erase(at, 1 + pick(std::min<size_t>(16, s.size() - at)));
        }
        break;
      case 4:  // duplicate a run
        if (!s.empty()) {
          const size_t at = pick(s.size());
          const std::string run = s.substr(at, 1 + pick(32));
          s.insert(pick(s.size() + 1), run);
        }
        break;
      case 5:  // truncate
        s.resize(pick(s.size() + 1));
        break;
      default:  // splice: a head of this input, a tail of another
        if (!other.empty()) s = s.substr(0, pick(s.size() + 1)) + other.substr(pick(other.size()));
        break;
    }
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  int mutations = 500;
  uint64_t seed = 12;
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--mutations" && i + 1 < argc) {
      mutations = std::atoi(argv[++i]);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (fs::is_directory(a)) {
      for (const auto& e : fs::directory_iterator(a)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
    } else if (fs::is_regular_file(a)) {
      files.push_back(a);
    } else {
      std::fprintf(stderr, "replay: error: '%s' is not a file or folder\n", a.c_str());
      return 2;
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: %s [--mutations N] [--seed S] PATH...  (no corpus files given)\n", argv[0]);
    return 2;
  }
  std::sort(files.begin(), files.end());
  std::vector<std::string> inputs;
  for (const auto& f : files) inputs.push_back(ReadFile(f));
  for (int sig : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, OnCrash);

  const auto t0 = std::chrono::steady_clock::now();
  std::mt19937_64 rng(seed);
  size_t executions = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    g_name = files[i].filename().string();
    Run(inputs[i]);
    ++executions;
    for (int m = 0; m < mutations; ++m) {
      Run(Mutate(inputs[i], inputs[rng() % inputs.size()], &rng));
      ++executions;
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("replay: %zu corpus inputs, %zu executions, 0 crashes, %.2f s\n", inputs.size(), executions, s);
  return 0;
}
