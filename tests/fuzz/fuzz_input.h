#pragma once
// Helpers shared by the fuzz targets of tests/fuzz (each a LLVMFuzzerTestOneInput, built for
// libFuzzer with clang and for the replay driver replay_main.cc with any compiler).
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

namespace birdseye::fuzz {

// The fuzzer's bytes as a file that loaders taking only a path can open: an anonymous
// memory file (memfd) named /proc/self/fd/N, gone when this object is. Nothing touches disk.
// For loaders whose text entry point belongs to another module (YAML: field, camera, scene, world;
// the positions CSV). Not thread-safe (one per input).
class MemoryFile {
 public:
  MemoryFile(const uint8_t* data, size_t size) : fd_(::memfd_create("birdseye-fuzz", MFD_CLOEXEC)) {
    size_t at = 0;
    while (fd_ >= 0 && at < size) {
      const ssize_t n = ::write(fd_, data + at, size - at);
      if (n <= 0) break;
      at += static_cast<size_t>(n);
    }
  }
  ~MemoryFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  // The path to open ("" when no memory file could be made).
  std::string path() const { return fd_ < 0 ? "" : "/proc/self/fd/" + std::to_string(fd_); }

 private:
  int fd_;
};

// Runs each of loads on the path of the bytes as a MemoryFile; a refusal (any std::exception)
// is the loader's answer, not a finding.
template <typename... Load>
void LoadEach(const uint8_t* data, size_t size, Load... loads) {
  const MemoryFile file(data, size);
  auto run = [&](auto load) {
    try {
      load(file.path());
    } catch (const std::exception&) {
    }
  };
  (run(loads), ...);
}

// The bytes as a string (for the parsers that take text or bytes).
inline std::string Bytes(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

}  // namespace birdseye::fuzz
