#include "net/keys.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::net {
namespace {
namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("birdseye_keys_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::string ErrorOf(const std::string& path, bool secret) {
  try {
    LoadKeyFile(path, secret);
  } catch (const util::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(KeyPair, PublicFollowsFromSecret) {
  const KeyPair a = GenerateKeyPair(), b = GenerateKeyPair();
  EXPECT_TRUE(IsZ85Key(a.public_z85));
  EXPECT_TRUE(IsZ85Key(a.secret_z85));
  EXPECT_NE(a.public_z85, b.public_z85);
  EXPECT_EQ(PublicOfSecret(a.secret_z85), a.public_z85);
  EXPECT_EQ(PublicOfSecret("short"), "");
  EXPECT_FALSE(IsZ85Key(std::string(40, '"')));  // '"' is not a Z85 character
}

TEST(KeyFiles, WrittenFilesLoadWithTheirModes) {
  const fs::path d = TempDir("write");
  const KeyPair pair = WriteKeyPair(d.string(), "zone3");
  struct stat st {};
  ASSERT_EQ(::stat((d / "zone3.secret").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(::stat((d / "zone3.public").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  EXPECT_EQ(LoadKeyFile((d / "zone3.public").string(), false), pair.public_z85);
  EXPECT_EQ(LoadKeyFile((d / "zone3.secret").string(), true), pair.secret_z85);
  fs::remove_all(d);
}

TEST(KeyFiles, NeverOverwritesAndRefusesPathNames) {
  const fs::path d = TempDir("overwrite");
  const KeyPair first = WriteKeyPair(d.string(), "r1");
  EXPECT_THROW(WriteKeyPair(d.string(), "r1"), util::ConfigError);
  EXPECT_EQ(LoadKeyFile((d / "r1.secret").string(), true), first.secret_z85) << "the first key stays";
  fs::remove(d / "r1.public");  // half a pair left: still refused, the secret is not replaced
  EXPECT_THROW(WriteKeyPair(d.string(), "r1"), util::ConfigError);
  EXPECT_FALSE(fs::exists(d / "r1.public"));
  for (const std::string bad : {"../x", "a/b", ".hidden", ""}) EXPECT_THROW(WriteKeyPair(d.string(), bad), util::ConfigError) << bad;
  fs::remove_all(d);
}

TEST(KeyFiles, ErrorsNameTheFileAndWhatWasExpected) {
  const fs::path d = TempDir("errors");
  WriteKeyPair(d.string(), "a");
  const std::string secret = (d / "a.secret").string();
  ::chmod(secret.c_str(), 0640);
  EXPECT_NE(ErrorOf(secret, true).find(secret + ": secret key readable by group or other (mode 0640): expected mode 0600"), std::string::npos)
      << ErrorOf(secret, true);
  EXPECT_EQ(ErrorOf((d / "a.public").string(), false), "") << "public keys may be world-readable";
  const std::string junk = (d / "junk.public").string();
  std::ofstream(junk) << "not a key\n";
  EXPECT_NE(ErrorOf(junk, false).find(junk + ": expected one 40-character Z85 CURVE key"), std::string::npos) << ErrorOf(junk, false);
  const std::string missing = (d / "missing.public").string();
  EXPECT_NE(ErrorOf(missing, false).find(missing + ": cannot read the key file"), std::string::npos);
  EXPECT_NE(ErrorOf(d.string(), false).find("expected a key file"), std::string::npos);
  fs::remove_all(d);
}

}  // namespace
}  // namespace birdseye::net
