// birdseye-netfault-proxy: a TCP proxy that delays every chunk it reads by delay +- jitter
// (uniform, drawn per chunk, seeded), each direction of each connection on its own, and keeps
// the byte order of each direction (a chunk never overtakes the one before it: its due time is
// at least the previous chunk's). The same distribution both ways, so the mean one-way delays
// are equal and a clock estimate across it has nothing to be biased by. Used by
// tests/netfault_test and tests/netfault/run.sh between a node and its aggregator (the kernel
// here has no netem). One thread, poll(); runs until --seconds pass or SIGTERM/SIGINT, then
// prints one line of figures.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/util/clock.h"
#include "core/util/tool_main.h"

namespace {

using birdseye::util::MonotonicNs;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

struct ProxyOptions {
  std::vector<std::string> forwards;  // --forward LISTEN_IP:PORT=CONNECT_IP:PORT (one or more)
  double delay_ms = 50;               // --delay: mean one-way delay added to every chunk, ms (0..10000)
  double jitter_ms = 20;              // --jitter: half-width of the uniform spread about it, ms (0..--delay)
  uint64_t seed = 1;                  // --seed: of the delays
  double seconds = 0;                 // --seconds: stop after this long (0: until a signal)

  bool Check(std::string* why) const {
    if (forwards.empty()) return *why = "--forward: expected LISTEN_IP:PORT=CONNECT_IP:PORT, got none", false;
    if (!(delay_ms >= 0 && delay_ms <= 10000)) return *why = "--delay: expected 0..10000 ms", false;
    if (!(jitter_ms >= 0 && jitter_ms <= delay_ms)) return *why = "--jitter: expected 0..--delay ms", false;
    if (!(seconds >= 0 && seconds <= 86400)) return *why = "--seconds: expected 0..86400", false;
    return true;
  }
};

sockaddr_in ParseAddress(const std::string& text) {
  const size_t colon = text.rfind(':');
  sockaddr_in a{};
  a.sin_family = AF_INET;
  if (colon == std::string::npos || inet_pton(AF_INET, text.substr(0, colon).c_str(), &a.sin_addr) != 1) {
    throw std::invalid_argument("--forward: expected IPv4:PORT, got '" + text + "'");
  }
  const int port = std::stoi(text.substr(colon + 1));
  if (port < 1 || port > 65535) throw std::invalid_argument("--forward: port out of 1..65535 in '" + text + "'");
  a.sin_port = htons(static_cast<uint16_t>(port));
  return a;
}

void NonBlocking(int fd) { fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK); }

// One direction of one connection: chunks read from `from`, written to `to` when due.
struct Direction {
  int from = -1, to = -1;
  struct Chunk {
    int64_t due_ns;
    std::string bytes;
  };
  std::deque<Chunk> queue;
  size_t written = 0;       // of queue.front()
  int64_t last_due_ns = 0;  // order kept: no chunk is due before the one ahead of it
  bool eof = false;         // `from` ended: shut `to` down once the queue drained
  bool shut = false;
};

struct Connection {
  Direction up, down;  // client -> server, server -> client
  bool dead = false;
  ~Connection() {
    if (up.from >= 0) close(up.from);
    if (up.to >= 0) close(up.to);
  }
};

struct Figures {
  uint64_t connections = 0, chunks = 0, bytes = 0;
  double delay_sum_ms = 0;
};

class Proxy {
 public:
  explicit Proxy(const ProxyOptions& o) : options_(o), rng_(o.seed) {
    for (const auto& f : o.forwards) {
      const size_t eq = f.find('=');
      if (eq == std::string::npos) throw std::invalid_argument("--forward: expected LISTEN=CONNECT, got '" + f + "'");
      Listener l;
      const sockaddr_in listen_at = ParseAddress(f.substr(0, eq));
      l.target = ParseAddress(f.substr(eq + 1));
      l.fd = socket(AF_INET, SOCK_STREAM, 0);
      const int one = 1;
      setsockopt(l.fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
      if (bind(l.fd, reinterpret_cast<const sockaddr*>(&listen_at), sizeof listen_at) != 0 || listen(l.fd, 16) != 0) {
        throw std::runtime_error("--forward: cannot listen on " + f.substr(0, eq) + ": " + std::strerror(errno));
      }
      NonBlocking(l.fd);
      listeners_.push_back(l);
    }
  }
  ~Proxy() {
    for (const auto& l : listeners_) close(l.fd);
  }

  void Run() {
    const int64_t end_ns = options_.seconds > 0 ? MonotonicNs() + static_cast<int64_t>(options_.seconds * 1e9) : INT64_MAX;
    while (!g_stop && MonotonicNs() < end_ns) {
      std::vector<pollfd> fds;
      for (const auto& l : listeners_) fds.push_back({l.fd, POLLIN, 0});
      for (auto& c : connections_) {
        for (Direction* d : {&c->up, &c->down}) {
          // A chunk still due after the last Write is blocked on a full socket: wait until it drains.
          const bool blocked = !d->queue.empty() && d->queue.front().due_ns <= MonotonicNs();
          fds.push_back({d->eof ? -1 : d->from, POLLIN, 0});
          fds.push_back({blocked ? d->to : -1, POLLOUT, 0});
        }
      }
      poll(fds.data(), fds.size(), TimeoutMs());
      size_t k = 0;
      for (auto& l : listeners_) {
        if (fds[k++].revents & POLLIN) Accept(l);
      }
      const int64_t now = MonotonicNs();
      for (auto& c : connections_) {
        if (k >= fds.size()) break;  // accepted during this round: polled next time
        for (Direction* d : {&c->up, &c->down}) {
          const short in = fds[k].revents;
          k += 2;
          if (in & (POLLIN | POLLHUP | POLLERR)) Read(d, now, c.get());
          Write(d, MonotonicNs(), c.get());
        }
      }
      std::erase_if(connections_, [](const std::unique_ptr<Connection>& c) {
        return c->dead || (c->up.shut && c->down.shut);
      });
    }
    std::printf("birdseye-netfault-proxy: %llu connections, %llu chunks, %llu bytes, mean added delay %.2f ms\n",
                static_cast<unsigned long long>(figures_.connections), static_cast<unsigned long long>(figures_.chunks),
                static_cast<unsigned long long>(figures_.bytes), figures_.chunks ? figures_.delay_sum_ms / figures_.chunks : 0.0);
    std::fflush(stdout);
  }

 private:
  struct Listener {
    int fd = -1;
    sockaddr_in target{};
  };

  // Until the next chunk falls due (those already due wait for POLLOUT), at most 50 ms.
  int TimeoutMs() const {
    const int64_t now = MonotonicNs();
    int64_t next = now + 50'000'000;
    for (const auto& c : connections_) {
      for (const Direction* d : {&c->up, &c->down}) {
        if (!d->queue.empty() && d->queue.front().due_ns > now) next = std::min(next, d->queue.front().due_ns);
      }
    }
    return static_cast<int>((next - now + 999'999) / 1'000'000);
  }

  void Accept(const Listener& l) {
    const int client = accept(l.fd, nullptr, nullptr);
    if (client < 0) return;
    // The server is local to the proxy: a blocking connect is answered at once.
    const int server = socket(AF_INET, SOCK_STREAM, 0);
    if (connect(server, reinterpret_cast<const sockaddr*>(&l.target), sizeof l.target) != 0) {
      close(client);
      close(server);
      return;  // nobody there yet: the client reconnects
    }
    const int one = 1;
    for (int fd : {client, server}) {
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      NonBlocking(fd);
    }
    auto c = std::make_unique<Connection>();
    c->up.from = c->down.to = client;
    c->up.to = c->down.from = server;
    connections_.push_back(std::move(c));
    ++figures_.connections;
  }

  void Read(Direction* d, int64_t now, Connection* c) {
    char buffer[65536];
    const ssize_t n = read(d->from, buffer, sizeof buffer);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return;
    if (n < 0) {
      c->dead = true;
      return;
    }
    if (n == 0) {
      d->eof = true;
      return;
    }
    std::uniform_real_distribution<double> spread(-options_.jitter_ms, options_.jitter_ms);
    const double delay_ms = options_.delay_ms + spread(rng_);
    const int64_t due = std::max(now + static_cast<int64_t>(delay_ms * 1e6), d->last_due_ns);
    d->last_due_ns = due;
    d->queue.push_back({due, std::string(buffer, static_cast<size_t>(n))});
    ++figures_.chunks;
    figures_.bytes += static_cast<uint64_t>(n);
    figures_.delay_sum_ms += (due - now) * 1e-6;
  }

  static void Write(Direction* d, int64_t now, Connection* c) {
    while (!d->queue.empty() && d->queue.front().due_ns <= now) {
      const std::string& bytes = d->queue.front().bytes;
      const ssize_t n = send(d->to, bytes.data() + d->written, bytes.size() - d->written, MSG_NOSIGNAL);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) return;
      if (n < 0) {
        c->dead = true;
        return;
      }
      d->written += static_cast<size_t>(n);
      if (d->written < bytes.size()) return;
      d->queue.pop_front();
      d->written = 0;
    }
    if (d->eof && d->queue.empty() && !d->shut) {
      shutdown(d->to, SHUT_WR);
      d->shut = true;
    }
  }

  ProxyOptions options_;
  std::mt19937_64 rng_;
  std::vector<Listener> listeners_;
  std::vector<std::unique_ptr<Connection>> connections_;
  Figures figures_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"birdseye-netfault-proxy: a TCP proxy adding delay +- jitter (uniform, per chunk, byte order kept) both ways"};
  ProxyOptions o;
  std::string log_level = "info";
  app.add_option("--forward", o.forwards, "LISTEN_IP:PORT=CONNECT_IP:PORT (repeat for more ports)")->required();
  app.add_option("--delay", o.delay_ms, "mean one-way delay added, ms (0..10000)")->capture_default_str();
  app.add_option("--jitter", o.jitter_ms, "half-width of the uniform spread, ms (0..--delay)")->capture_default_str();
  app.add_option("--seed", o.seed, "seed of the delays")->capture_default_str();
  app.add_option("--seconds", o.seconds, "stop after this long (0: until SIGTERM)")->capture_default_str();
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")->capture_default_str();
  return birdseye::util::RunTool(app, argc, argv, "birdseye-netfault-proxy", log_level, [&] {
    std::string why;
    if (!o.Check(&why)) throw std::invalid_argument(why);
    std::signal(SIGTERM, OnSignal);
    std::signal(SIGINT, OnSignal);
    Proxy proxy(o);
    proxy.Run();
    return 0;
  });
}
