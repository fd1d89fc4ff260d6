#pragma once
// CURVE key files (ZeroMQ's CurveZMQ, Curve25519): the Z85 text of a 32-byte key, 40 characters
// and a newline, one key per file. `birdseye-keys generate --out DIR NAME` writes
// DIR/NAME.public (mode 0644) and DIR/NAME.secret (mode 0600). The public key is derived from the
// secret one when needed, so a program is given only its own .secret file and, as a client, the
// server's .public file.
//
// Secret files readable by group or other are refused (like ssh's private keys): a key that
// others on the machine could read identifies nobody.
#include <string>

namespace birdseye::net {

// A key pair as Z85 text (40 characters each).
struct KeyPair {
  std::string public_z85;
  std::string secret_z85;
};

// A fresh key pair (zmq_curve_keypair). Throws std::runtime_error when libzmq was built without
// CURVE.
KeyPair GenerateKeyPair();

// The public key of a secret one (zmq_curve_public), Z85; "" when secret_z85 is not a valid key.
std::string PublicOfSecret(const std::string& secret_z85);

// True when text is 40 Z85 characters that decode to 32 bytes.
bool IsZ85Key(const std::string& text);

// A key as its first 8 Z85 characters and "...", for logs ("rq:rM>}U...").
std::string ShortKey(const std::string& z85);

// A key file's key (Z85, surrounding white space removed). Throws util::ConfigError naming the
// file when it cannot be read or does not hold exactly one 40-character Z85 key; for a secret
// file (secret = true) also when group or other may read it ("chmod 600 FILE").
std::string LoadKeyFile(const std::string& path, bool secret);

// Writes dir/name.public and dir/name.secret (creating dir, mode 0700 if new). Refuses (throws
// util::ConfigError naming the file) when either file exists or name is not a plain file name
// (letters, digits, '.', '_', '-'; not starting with '.'). Returns the pair written.
KeyPair WriteKeyPair(const std::string& dir, const std::string& name);

}  // namespace birdseye::net
