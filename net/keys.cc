#include "net/keys.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <zmq.h>

#include "core/util/config_error.h"

namespace birdseye::net {

namespace {
constexpr size_t kZ85KeyChars = 40;

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

bool PlainName(const std::string& name) {
  if (name.empty() || name[0] == '.' || name.size() > 200) return false;
  for (const char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) return false;
  }
  return true;
}

// Creates path with mode and writes text; throws naming the file when it exists or fails.
void WriteNew(const std::filesystem::path& path, const std::string& text, mode_t mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) {
    if (errno == EEXIST) throw util::ConfigError(path.string(), "", "exists: refusing to overwrite a key (remove it first)");
    throw util::ConfigError(path.string(), "", std::string("cannot create: ") + std::strerror(errno));
  }
  // The umask may have widened nothing but may have narrowed: set the mode exactly.
  const bool ok = ::fchmod(fd, mode) == 0 && ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  const int saved = errno;
  ::close(fd);
  if (!ok) throw util::ConfigError(path.string(), "", std::string("cannot write: ") + std::strerror(saved));
}
}  // namespace

KeyPair GenerateKeyPair() {
  std::array<char, 41> pub{}, sec{};
  if (zmq_curve_keypair(pub.data(), sec.data()) != 0) {
    throw std::runtime_error(std::string("cannot make a CURVE key pair: ") + zmq_strerror(zmq_errno()) +
                             " (libzmq built without CURVE?)");
  }
  return {pub.data(), sec.data()};
}

std::string PublicOfSecret(const std::string& secret_z85) {
  if (!IsZ85Key(secret_z85)) return "";
  std::array<char, 41> pub{};
  if (zmq_curve_public(pub.data(), secret_z85.c_str()) != 0) return "";
  return pub.data();
}

bool IsZ85Key(const std::string& text) {
  if (text.size() != kZ85KeyChars) return false;
  std::array<uint8_t, 32> bytes{};
  return zmq_z85_decode(bytes.data(), text.c_str()) != nullptr;
}

std::string ShortKey(const std::string& z85) { return z85.substr(0, 8) + "..."; }

std::string LoadKeyFile(const std::string& path, bool secret) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw util::ConfigError(path, "", std::string("cannot read the key file: ") + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) throw util::ConfigError(path, "", "expected a key file, got something else (a folder?)");
  if (secret && (st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof(mode), "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw util::ConfigError(path, "", std::string("secret key readable by group or other (mode ") + mode +
                                          "): expected mode 0600 (chmod 600 " + path + ")");
  }
  if (st.st_size > 4096) throw util::ConfigError(path, "", "expected one 40-character Z85 key, got a file of " + std::to_string(st.st_size) + " bytes");
  std::ifstream in(path);
  if (!in) throw util::ConfigError(path, "", std::string("cannot read the key file: ") + std::strerror(errno));
  std::stringstream text;
  text << in.rdbuf();
  const std::string key = Trim(text.str());
  if (!IsZ85Key(key)) {
    throw util::ConfigError(path, "", "expected one 40-character Z85 CURVE key (birdseye-keys generate), got " +
                                          std::to_string(key.size()) + " characters" +
                                          (key.size() == kZ85KeyChars ? " that are not Z85" : ""));
  }
  return key;
}

KeyPair WriteKeyPair(const std::string& dir, const std::string& name) {
  if (!PlainName(name)) {
    throw util::ConfigError(dir, "", "key name '" + name + "': expected a plain file name (letters, digits, . _ -), e.g. zone3");
  }
  const std::filesystem::path d(dir);
  std::error_code ec;
  if (!std::filesystem::exists(d)) {
    std::filesystem::create_directories(d, ec);
    if (ec) throw util::ConfigError(dir, "", "cannot create the folder: " + ec.message());
    ::chmod(d.c_str(), 0700);
  }
  const auto pub_path = d / (name + ".public"), sec_path = d / (name + ".secret");
  for (const auto& p : {pub_path, sec_path}) {
    if (std::filesystem::exists(p, ec)) throw util::ConfigError(p.string(), "", "exists: refusing to overwrite a key (remove it first)");
  }
  const KeyPair pair = GenerateKeyPair();
  WriteNew(sec_path, pair.secret_z85 + "\n", 0600);
  WriteNew(pub_path, pair.public_z85 + "\n", 0644);
  return pair;
}

}  // namespace birdseye::net
