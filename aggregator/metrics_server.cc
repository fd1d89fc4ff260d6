#include "aggregator/metrics_server.h"

#include <arpa/inet.h>
#include <civetweb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <string_view>
#include <thread>

#include <spdlog/fmt/fmt.h>

#include "core/util/config_error.h"

namespace birdseye::aggregator {

std::optional<MetricsEndpoint> ParseMetricsEndpoint(const std::string& text, std::string* why) {
  auto fail = [&](const std::string& reason) {
    util::Reject(why, "--metrics: " + reason +
                          " (expected tcp://*:PORT, tcp://HOST:PORT, tcp://[IPV6]:PORT, :PORT or PORT, PORT 0..65535)");
    return std::nullopt;
  };
  std::string_view rest = text;
  const bool tcp = rest.starts_with("tcp://");
  if (tcp) {
    rest.remove_prefix(6);
  } else if (rest.find("://") != std::string_view::npos) {
    return fail("'" + text + "' is not a tcp:// address");
  }
  const size_t colon = rest.rfind(':');
  if (tcp && colon == std::string_view::npos) return fail("'" + text + "' has no port");
  MetricsEndpoint e;
  std::string_view port = rest;
  if (colon != std::string_view::npos) {
    e.host = std::string(rest.substr(0, colon));
    port = rest.substr(colon + 1);
  }
  if (e.host == "*") e.host.clear();
  if (e.host.size() >= 2 && e.host.front() == '[' && e.host.back() == ']') {
    e.host = e.host.substr(1, e.host.size() - 2);
    in6_addr address{};
    if (inet_pton(AF_INET6, e.host.c_str(), &address) != 1) return fail("'" + text + "': not an IPv6 address in [ ]");
    e.ipv6 = true;
  } else if (e.host.find_first_of(":[]/ ") != std::string::npos) {
    return fail("'" + text + "': an IPv4 host, * or [IPv6 address] only");
  }
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), e.port);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || e.port < 0 || e.port > 65535) {
    return fail("'" + text + "' has no valid port");
  }
  return e;
}

bool MetricsServerOptions::Check(std::string* why) const {
  if (!ParseMetricsEndpoint(listen, why)) return false;
  if (threads < 1 || threads > 16) return util::Reject(why, "metrics server threads must be within [1, 16], got " + std::to_string(threads));
  return true;
}

std::unique_ptr<MetricsServer> MetricsServer::Start(const MetricsServerOptions& options, Render render, std::string* why) {
  if (!options.Check(why)) return nullptr;
  const MetricsEndpoint endpoint = *ParseMetricsEndpoint(options.listen, why);
  const std::string ports = endpoint.ipv6         ? fmt::format("[{}]:{}", endpoint.host, endpoint.port)
                            : endpoint.host.empty() ? std::to_string(endpoint.port)
                                                    : fmt::format("{}:{}", endpoint.host, endpoint.port);
  const std::string threads = std::to_string(options.threads);
  // No document_root: civetweb serves no files, only the handler below.
  const char* config[] = {"listening_ports", ports.c_str(), "num_threads", threads.c_str(), "request_timeout_ms", "10000",
                          "enable_keep_alive", "no", nullptr};
  // Debian 12's libcivetweb1 (1.15) is built without IPv6 (feature 8): say so rather than
  // civetweb's "Failed to setup server ports".
  if (endpoint.ipv6 && !mg_check_feature(8)) {
    util::Reject(why, fmt::format("--metrics {}: this system's civetweb has no IPv6 support; use tcp://*:{} or an IPv4 address",
                                  options.listen, endpoint.port));
    return nullptr;
  }
  std::unique_ptr<MetricsServer> server(new MetricsServer(std::move(render)));
  mg_init_library(0);
  mg_callbacks callbacks;
  std::memset(&callbacks, 0, sizeof callbacks);
  // civetweb's own error lines (bad requests, ...) would go to stderr unasked; keep it quiet.
  callbacks.log_message = [](const mg_connection*, const char*) { return 1; };
  char error_text[256] = "";
  unsigned error_code = 0;
  mg_error_data error{&error_code, error_text, sizeof error_text};
  mg_init_data init{&callbacks, server.get(), config};
  server->context_ = mg_start2(&init, &error);
  if (!server->context_) {
    mg_exit_library();
    util::Reject(why, fmt::format("--metrics {}: cannot serve on {}: {}", options.listen, ports, error_text));
    return nullptr;
  }
  mg_set_request_handler(server->context_, "/", &MetricsServer::Handle, server.get());
  mg_server_port bound[4];
  const int n = mg_get_server_ports(server->context_, 4, bound);
  server->port_ = n > 0 ? bound[0].port : endpoint.port;
  server->wake_ipv6_ = endpoint.ipv6;
  server->wake_host_ = endpoint.ipv6 ? (endpoint.host == "::" ? "::1" : endpoint.host)
                                     : (endpoint.host.empty() || endpoint.host == "0.0.0.0" ? "127.0.0.1" : endpoint.host);
  return server;
}

namespace {
// Opens and closes one TCP connection to host:port; false when it cannot connect.
bool Knock(const std::string& host, int port, bool ipv6) {
  const int fd = ::socket(ipv6 ? AF_INET6 : AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  bool ok = false;
  if (ipv6) {
    sockaddr_in6 a{};
    a.sin6_family = AF_INET6;
    a.sin6_port = htons(static_cast<uint16_t>(port));
    ok = inet_pton(AF_INET6, host.c_str(), &a.sin6_addr) == 1 &&
         ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  } else {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    ok = inet_pton(AF_INET, host.c_str(), &a.sin_addr) == 1 &&
         ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  }
  ::close(fd);
  return ok;
}
}  // namespace

MetricsServer::~MetricsServer() {
  if (!context_) return;
  // civetweb's master thread polls the listening socket with a fixed 2 s timeout
  // (SOCKET_TIMEOUT_QUANTUM) and looks at the stop flag only when the poll returns, so
  // mg_stop alone takes up to 2 s. A connection makes the poll return at once: knock until
  // mg_stop (on its own thread, as it blocks) has seen the flag.
  std::atomic<bool> stopped{false};
  std::thread stopper([this, &stopped] {
    mg_stop(context_);
    stopped = true;
  });
  for (int i = 0; i < 300 && !stopped; ++i) {
    Knock(wake_host_, port_, wake_ipv6_);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  stopper.join();
  mg_exit_library();
}

int MetricsServer::Handle(mg_connection* connection, void* self) {
  const mg_request_info* request = mg_get_request_info(connection);
  const std::string_view uri = request->local_uri ? request->local_uri : "";
  const std::string_view method = request->request_method ? request->request_method : "";
  auto reply = [connection](int status, std::string_view reason, std::string_view type, const std::string& extra,
                            const std::string& body) {
    mg_printf(connection, "HTTP/1.1 %d %.*s\r\nContent-Type: %.*s\r\nContent-Length: %zu\r\n%sConnection: close\r\n\r\n",
              status, static_cast<int>(reason.size()), reason.data(), static_cast<int>(type.size()), type.data(), body.size(),
              extra.c_str());
    mg_write(connection, body.data(), body.size());
    return status;
  };
  constexpr std::string_view kText = "text/plain; charset=utf-8";
  if (uri != "/metrics") return reply(404, "Not Found", kText, "", "not found: only GET /metrics is served\n");
  if (method != "GET") return reply(405, "Method Not Allowed", kText, "Allow: GET\r\n", "method not allowed: GET only\n");
  return reply(200, "OK", "text/plain; version=0.0.4; charset=utf-8", "", static_cast<MetricsServer*>(self)->render_());
}

RecordingCounters RecordingTally::Update(const std::vector<std::string>& segments, uint64_t messages) {
  auto size_of = [](const std::string& path, uint64_t fallback) {
    std::error_code ec;
    const auto n = std::filesystem::file_size(path, ec);
    return ec ? fallback : static_cast<uint64_t>(n);
  };
  if (!segments.empty() && segments.back() != open_path_) {
    if (!open_path_.empty()) closed_bytes_ += size_of(open_path_, open_bytes_);
    open_path_ = segments.back();
    open_bytes_ = 0;
    ++segments_;
  }
  if (!open_path_.empty()) open_bytes_ = size_of(open_path_, open_bytes_);
  RecordingCounters c;
  c.enabled = true;
  c.bytes = closed_bytes_ + open_bytes_;
  c.segments = segments_;
  c.messages = messages;
  return c;
}

}  // namespace birdseye::aggregator
