#pragma once
// The robot side of the belief channel: a robot (or a student's program) sends its own pose
// estimate, and the objects it believes it sees, to the aggregator's ingest endpoint. Linked by
// C++ robot code; other languages send the same two-part ZeroMQ message (topic
// "birdseye/belief", then a serialized birdseye.v1.Belief) on a PUSH socket.
//
// Times: Belief::t_ns is the estimate's time on the aggregator clock (robots on NTP/chrony can
// use their wall clock); 0 lets the aggregator use the time it received the message.
#include <cstdint>
#include <memory>
#include <string>

#include "core/messages/messages.h"
#include "net/security.h"

namespace birdseye::aggregator {

// What birdseye-belief sends and how (the tool's options; BeliefSender takes endpoint and
// queue_limit).
struct BeliefSendOptions {
  std::string endpoint = "tcp://127.0.0.1:5555";  // aggregator ingest endpoint (PUSH, connected)
  int queue_limit = 1000;       // messages queued before Send drops (or blocks), count
  std::string robot;            // the believing robot's name (required)
  std::string trajectory;       // belief poses, TUM or CSV ("": none)
  std::string observations;     // believed objects, CSV t,label,x,y ("": none)
  bool restamp = false;         // shift times so the first belief is now, send in real time
  double speed = 1.0;           // with restamp: replay speed factor
  net::ClientKeyFiles keys;     // --secret-key (the robot's), --aggregator-key: CURVE ("": off)
  // True when usable; otherwise false with *why naming the option (--aggregator, --robot,
  // --trajectory/--objects, --speed, --queue-limit, --secret-key, --aggregator-key) and what it
  // accepts.
  bool Check(std::string* why) const;
};

class BeliefSender {
 public:
  // Connects a PUSH socket to endpoint (the aggregator may start later; ZeroMQ reconnects).
  // curve: off, or the robot's keys as a CURVE client: key texts (Z85) in a net::Curve{kClient,
  // secret, aggregator public}, or from files with net::ClientKeyFiles{secret, public}.Load().
  // A keyed aggregator takes beliefs only of the robot whose key this is (docs/security.md).
  // Throws util::ConfigError naming the endpoint when it is malformed, std::invalid_argument
  // when a key is not Z85.
  explicit BeliefSender(const std::string& endpoint, int queue_limit = 1000, const net::Curve& curve = {});
  ~BeliefSender();
  BeliefSender(const BeliefSender&) = delete;
  BeliefSender& operator=(const BeliefSender&) = delete;

  // Never blocks unless told to: false (and counted in dropped()) when the outgoing queue is
  // full, or after Flush.
  bool Send(const messages::Belief& belief, bool block = false);
  // Closes the socket, waiting up to timeout_ms for queued messages to leave (call once, before
  // exiting).
  void Flush(int timeout_ms);
  uint64_t sent() const { return sent_; }
  uint64_t dropped() const { return dropped_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  uint64_t sent_ = 0, dropped_ = 0;
};

}  // namespace birdseye::aggregator
