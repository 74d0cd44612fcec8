#include "trimo/net/http_admission.h"

#include <fmt/format.h>

// Boost 1.74's Asio needs <utility> first (see connection.h).
#include <utility>
// clang-format off
#include <boost/asio/ip/address.hpp>
// clang-format on

#include "trimo/net/token.h"
#include "trimo/util/status.h"

namespace trimo {

SplitTarget SplitRequestTarget(std::string_view target) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return {std::string(target), ""};
  return {std::string(target.substr(0, q)), std::string(target.substr(q + 1))};
}

bool IsLoopbackHost(std::string_view host_header) {
  std::string_view host = host_header;
  if (!host.empty() && host.front() == '[') {
    const auto close = host.find(']');
    if (close == std::string_view::npos) return false;
    host = host.substr(1, close - 1);
  } else if (const auto colon = host.rfind(':');
             colon != std::string_view::npos) {
    host = host.substr(0, colon);
  }
  if (host == "localhost") return true;
  boost::system::error_code ec;
  const auto address = boost::asio::ip::make_address(std::string(host), ec);
  return !ec && address.is_loopback();
}

std::string HostOfOrigin(std::string_view origin) {
  const auto scheme = origin.find("://");
  std::string_view host =
      scheme == std::string_view::npos ? origin : origin.substr(scheme + 3);
  if (const auto slash = host.find('/'); slash != std::string_view::npos)
    host = host.substr(0, slash);
  return std::string(host);
}

std::string QueryValue(std::string_view query, std::string_view key) {
  size_t at = 0;
  while (at <= query.size()) {
    size_t end = query.find('&', at);
    if (end == std::string_view::npos) end = query.size();
    const std::string_view pair = query.substr(at, end - at);
    if (pair.size() > key.size() && pair.substr(0, key.size()) == key &&
        pair[key.size()] == '=')
      return std::string(pair.substr(key.size() + 1));
    at = end + 1;
  }
  return "";
}

std::string HttpRefusal(const HttpRequestFacts& request,
                        const HttpAdmissionPolicy& policy) {
  if (policy.loopback && !IsLoopbackHost(request.host))
    return fmt::format("host '{}' is not this machine",
                       PrintableText(request.host));
  if (request.websocket_upgrade && !request.origin.empty() &&
      HostOfOrigin(request.origin) != request.host)
    return fmt::format("a page from {} may not read this viewer",
                       PrintableText(request.origin));
  const SplitTarget t = SplitRequestTarget(request.target);
  const bool data = t.path == "/ws" || t.path == "/state.json" ||
                    t.path == "/" || t.path == "/index.html";
  if (data && !policy.token.empty() &&
      !TokensMatch(policy.token, QueryValue(t.query, "token")))
    return "this viewer wants its token: open /?token=TOKEN";
  return "";
}

}  // namespace trimo
