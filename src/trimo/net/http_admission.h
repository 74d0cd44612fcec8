#pragma once

#include <string>
#include <string_view>

namespace trimo {

// What the viewer needs to know of one HTTP request to decide whether to
// answer it; everything from the untrusted request.
struct HttpRequestFacts {
  std::string target;  // "/ws?token=x"
  std::string host;    // the Host header
  std::string origin;  // the Origin header, or empty
  bool websocket_upgrade = false;
};

struct HttpAdmissionPolicy {
  // Listening on a loopback address: only this machine's names are
  // served (a page that re-binds its DNS name to 127.0.0.1 is refused).
  bool loopback = false;
  // If set, these paths want `?token=TOKEN`.
  std::string token;
};

// The target's path and query: "/ws?token=x" -> "/ws", "token=x".
struct SplitTarget {
  std::string path, query;
};
SplitTarget SplitRequestTarget(std::string_view target);

// Why the request may not be answered ("" if it may): a host name other
// than the machine's on loopback, a WebSocket opened by a page of another
// origin, a data path without the token. The reason is printable (control
// characters escaped).
std::string HttpRefusal(const HttpRequestFacts& request,
                        const HttpAdmissionPolicy& policy);

// "127.0.0.1:8080", "localhost", "[::1]:80": a name of this machine.
bool IsLoopbackHost(std::string_view host_header);
// "http://127.0.0.1:8080/x" -> "127.0.0.1:8080".
std::string HostOfOrigin(std::string_view origin);
// The value of `key` in a query string "a=1&token=x" (not percent-decoded:
// a token is plain text), or empty.
std::string QueryValue(std::string_view query, std::string_view key);

}  // namespace trimo
