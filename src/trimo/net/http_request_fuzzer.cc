// libFuzzer target: arbitrary bytes as an HTTP request to the viewer,
// through the parser with the viewer's limits and on to its admission
// check. Any crash, leak or undefined behaviour is a bug; a refused or
// malformed request is the expected outcome.

#include <cstddef>
#include <cstdint>
// Boost 1.74's Beast needs <utility> first (see connection.h).
#include <utility>
// clang-format off
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
// clang-format on

#include "trimo/net/http_admission.h"

namespace http = boost::beast::http;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  http::request_parser<http::string_body> parser;
  parser.header_limit(8192);
  parser.body_limit(8192);
  parser.eager(true);
  boost::beast::error_code ec;
  parser.put(boost::asio::buffer(data, size), ec);
  if (ec || !parser.is_header_done()) return 0;
  const auto& request = parser.get();
  trimo::HttpRequestFacts facts;
  facts.target = std::string(request.target());
  facts.host = std::string(request[http::field::host]);
  facts.origin = std::string(request[http::field::origin]);
  facts.websocket_upgrade = boost::beast::websocket::is_upgrade(request);
  (void)trimo::HttpRefusal(facts, {true, "token"});
  (void)trimo::HttpRefusal(facts, {false, ""});
  return 0;
}
