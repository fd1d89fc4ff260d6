#include "aggregator/metrics_testing.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <regex>
#include <set>

namespace birdseye::aggregator {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

void SkipBlanks(std::string_view* s) {
  while (!s->empty() && IsBlank(s->front())) s->remove_prefix(1);
}

// The leading run of characters up to a blank (or, with stop_at_brace, a '{').
std::string_view Token(std::string_view* s, bool stop_at_brace = false) {
  size_t n = 0;
  while (n < s->size() && !IsBlank((*s)[n]) && !(stop_at_brace && (*s)[n] == '{')) ++n;
  const std::string_view t = s->substr(0, n);
  s->remove_prefix(n);
  return t;
}

bool IsMetricName(std::string_view n) {
  static const std::regex re("[a-zA-Z_:][a-zA-Z0-9_:]*");
  return std::regex_match(n.begin(), n.end(), re);
}

bool IsLabelName(std::string_view n) {
  static const std::regex re("[a-zA-Z_][a-zA-Z0-9_]*");
  return std::regex_match(n.begin(), n.end(), re) && !n.starts_with("__");
}

std::optional<double> ParseValue(std::string_view v) {
  if (v == "NaN") return std::numeric_limits<double>::quiet_NaN();
  if (v == "+Inf" || v == "Inf") return std::numeric_limits<double>::infinity();
  if (v == "-Inf") return -std::numeric_limits<double>::infinity();
  static const std::regex re("[+-]?([0-9]+(\\.[0-9]*)?|\\.[0-9]+)([eE][+-]?[0-9]+)?");
  if (!std::regex_match(v.begin(), v.end(), re)) return std::nullopt;
  return std::strtod(std::string(v).c_str(), nullptr);
}

// Unescapes a docstring (\\ and \n only).
std::optional<std::string> UnescapeHelp(std::string_view s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '\\') {
      out += s[i];
      continue;
    }
    if (++i == s.size()) return std::nullopt;
    if (s[i] == '\\') out += '\\';
    else if (s[i] == 'n') out += '\n';
    else return std::nullopt;
  }
  return out;
}

std::string SeriesKey(const std::string& name, const std::map<std::string, std::string>& labels) {
  std::string key = name + '{';
  for (const auto& [k, v] : labels) key += k + "=\"" + v + "\"\x1f";
  return key + '}';
}

}  // namespace

std::string ParsedExposition::FamilyOf(const std::string& n) const {
  if (types.count(n)) return n;
  for (const std::string suffix : {"_bucket", "_sum", "_count"}) {
    if (n.size() > suffix.size() && n.ends_with(suffix)) {
      const std::string base = n.substr(0, n.size() - suffix.size());
      const auto it = types.find(base);
      if (it != types.end() && (it->second == "histogram" || it->second == "summary")) return base;
    }
  }
  return n;
}

std::optional<double> ParsedExposition::Value(const std::string& name, const std::map<std::string, std::string>& labels) const {
  for (const auto& s : samples) {
    if (s.name == name && s.labels == labels) return s.value;
  }
  return std::nullopt;
}

std::vector<ExpositionSample> ParsedExposition::Samples(const std::string& name) const {
  std::vector<ExpositionSample> out;
  for (const auto& s : samples) {
    if (s.name == name) out.push_back(s);
  }
  return out;
}

std::optional<ParsedExposition> ParseExposition(std::string_view text, std::string* why) {
  ParsedExposition out;
  int line_no = 0;
  auto fail = [&](const std::string& reason) {
    if (why) *why = "line " + std::to_string(line_no) + ": " + reason;
    return std::nullopt;
  };
  if (!text.empty() && text.back() != '\n') {
    line_no = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
    return fail("the last line does not end with a line feed");
  }
  std::set<std::string> series, closed_families, sampled_families;
  std::string current_family;
  while (!text.empty()) {
    ++line_no;
    const size_t eol = text.find('\n');
    std::string_view line = text.substr(0, eol);
    text.remove_prefix(eol + 1);
    SkipBlanks(&line);
    while (!line.empty() && IsBlank(line.back())) line.remove_suffix(1);
    if (line.empty()) continue;
    if (line.front() == '#') {
      line.remove_prefix(1);
      SkipBlanks(&line);
      const std::string_view keyword = Token(&line);
      if (keyword != "HELP" && keyword != "TYPE") continue;  // a plain comment
      SkipBlanks(&line);
      const std::string name(Token(&line));
      if (!IsMetricName(name)) return fail("'" + name + "' is not a metric name");
      if (sampled_families.count(name)) return fail(std::string(keyword) + " for " + name + " after its samples");
      SkipBlanks(&line);
      if (keyword == "HELP") {
        if (out.helps.count(name)) return fail("a second HELP for " + name);
        const auto help = UnescapeHelp(line);
        if (!help) return fail("bad escape in the HELP of " + name);
        out.helps[name] = *help;
      } else {
        static const std::set<std::string_view> kTypes = {"counter", "gauge", "histogram", "summary", "untyped"};
        if (out.types.count(name)) return fail("a second TYPE for " + name);
        if (!kTypes.count(line)) return fail("'" + std::string(line) + "' is not a metric type");
        out.types[name] = std::string(line);
      }
      continue;
    }
    ExpositionSample s;
    s.line = line_no;
    s.name = std::string(Token(&line, true));
    if (!IsMetricName(s.name)) return fail("'" + s.name + "' is not a metric name");
    if (!line.empty() && line.front() == '{') {
      line.remove_prefix(1);
      while (true) {
        SkipBlanks(&line);
        if (line.empty()) return fail("unterminated label set");
        if (line.front() == '}') {
          line.remove_prefix(1);
          break;
        }
        size_t n = 0;
        while (n < line.size() && line[n] != '=' && !IsBlank(line[n])) ++n;
        const std::string label(line.substr(0, n));
        line.remove_prefix(n);
        if (!IsLabelName(label)) return fail("'" + label + "' is not a label name");
        SkipBlanks(&line);
        if (line.empty() || line.front() != '=') return fail("no '=' after label " + label);
        line.remove_prefix(1);
        SkipBlanks(&line);
        if (line.empty() || line.front() != '"') return fail("label " + label + "'s value is not quoted");
        line.remove_prefix(1);
        std::string value;
        bool closed = false;
        while (!line.empty()) {
          const char c = line.front();
          line.remove_prefix(1);
          if (c == '"') {
            closed = true;
            break;
          }
          if (c != '\\') {
            value += c;
            continue;
          }
          if (line.empty()) break;
          const char e = line.front();
          line.remove_prefix(1);
          if (e == '\\') value += '\\';
          else if (e == '"') value += '"';
          else if (e == 'n') value += '\n';
          else return fail(std::string("bad escape \\") + e + " in label " + label);
        }
        if (!closed) return fail("label " + label + "'s value is not closed");
        if (!s.labels.emplace(label, value).second) return fail("label " + label + " twice");
        SkipBlanks(&line);
        if (!line.empty() && line.front() == ',') {
          line.remove_prefix(1);
        } else if (line.empty() || line.front() != '}') {
          return fail("expected ',' or '}' after label " + label);
        }
      }
    }
    if (line.empty() || !IsBlank(line.front())) return fail("no blank before the value of " + s.name);
    SkipBlanks(&line);
    const std::string_view value = Token(&line);
    const auto v = ParseValue(value);
    if (!v) return fail("'" + std::string(value) + "' is not a float");
    s.value = *v;
    SkipBlanks(&line);
    if (!line.empty()) {
      const std::string_view ts = Token(&line);
      static const std::regex re("-?[0-9]+");
      if (!std::regex_match(ts.begin(), ts.end(), re)) return fail("'" + std::string(ts) + "' is not a timestamp");
      s.timestamp_ms = std::strtoll(std::string(ts).c_str(), nullptr, 10);
      SkipBlanks(&line);
      if (!line.empty()) return fail("text after the timestamp");
    }
    const std::string family = out.FamilyOf(s.name);
    if (family != current_family) {
      if (closed_families.count(family)) return fail("the samples of " + family + " are not one group");
      if (!current_family.empty()) closed_families.insert(current_family);
      current_family = family;
    }
    sampled_families.insert(family);
    if (!series.insert(SeriesKey(s.name, s.labels)).second) return fail("series " + s.name + " twice");
    out.samples.push_back(std::move(s));
  }
  return out;
}

std::optional<HttpResponse> HttpRequest(int port, const std::string& method, const std::string& path, std::string* why,
                                        int timeout_ms) {
  auto fail = [why](const std::string& reason) {
    if (why) *why = reason;
    return std::nullopt;
  };
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return fail(std::string("socket: ") + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  timeval tv{timeout_ms / 1000, (timeout_ms % 1000) * 1000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    return fail("connect to 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno));
  }
  const std::string request = method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(request.size())) {
    return fail(std::string("send: ") + std::strerror(errno));
  }
  std::string raw;
  char buffer[4096];
  while (true) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n == 0) break;
    if (n < 0) return fail(std::string("recv: ") + std::strerror(errno));
    raw.append(buffer, static_cast<size_t>(n));
  }
  const size_t head_end = raw.find("\r\n\r\n");
  if (head_end == std::string::npos) return fail("no end of headers in " + std::to_string(raw.size()) + " bytes");
  HttpResponse r;
  const std::string head = raw.substr(0, head_end);
  r.body = raw.substr(head_end + 4);
  size_t pos = head.find("\r\n");
  const std::string status_line = head.substr(0, pos);
  static const std::regex status_re("HTTP/1\\.[01] ([0-9]{3})( .*)?");
  std::smatch m;
  if (!std::regex_match(status_line, m, status_re)) return fail("bad status line '" + status_line + "'");
  r.status = std::stoi(m[1]);
  while (pos != std::string::npos) {
    const size_t start = pos + 2;
    pos = head.find("\r\n", start);
    const std::string header = head.substr(start, pos == std::string::npos ? std::string::npos : pos - start);
    const size_t colon = header.find(':');
    if (colon == std::string::npos) return fail("bad header line '" + header + "'");
    std::string name = header.substr(0, colon), value = header.substr(colon + 1);
    for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    while (!value.empty() && IsBlank(value.front())) value.erase(0, 1);
    while (!value.empty() && IsBlank(value.back())) value.pop_back();
    r.headers[name] = value;
  }
  if (const auto it = r.headers.find("content-length"); it != r.headers.end() && std::to_string(r.body.size()) != it->second) {
    return fail("Content-Length " + it->second + " but " + std::to_string(r.body.size()) + " bytes of body");
  }
  return r;
}

}  // namespace birdseye::aggregator
