#include "trimo/net/http_admission.h"

#include <gtest/gtest.h>

namespace trimo {
namespace {

TEST(HttpAdmission, HostNamesOfThisMachine) {
  EXPECT_TRUE(IsLoopbackHost("127.0.0.1:8080"));
  EXPECT_TRUE(IsLoopbackHost("127.0.0.1"));
  EXPECT_TRUE(IsLoopbackHost("localhost:80"));
  EXPECT_TRUE(IsLoopbackHost("[::1]:8080"));
  EXPECT_TRUE(IsLoopbackHost("127.5.0.1:1"));
  EXPECT_FALSE(IsLoopbackHost("evil.example:8080"));
  EXPECT_FALSE(IsLoopbackHost("192.168.1.4:8080"));
  EXPECT_FALSE(IsLoopbackHost("[::1"));
  EXPECT_FALSE(IsLoopbackHost(""));
}

TEST(HttpAdmission, OriginsAndQueries) {
  EXPECT_EQ(HostOfOrigin("http://127.0.0.1:8080"), "127.0.0.1:8080");
  EXPECT_EQ(HostOfOrigin("https://a.example/x/y"), "a.example");
  EXPECT_EQ(QueryValue("a=1&token=xyz", "token"), "xyz");
  EXPECT_EQ(QueryValue("tokens=1&token=", "token"), "");
  EXPECT_EQ(QueryValue("tokenx=1", "token"), "");
  EXPECT_EQ(QueryValue("", "token"), "");
  const SplitTarget t = SplitRequestTarget("/ws?token=a?b");
  EXPECT_EQ(t.path, "/ws");
  EXPECT_EQ(t.query, "token=a?b");
}

TEST(HttpAdmission, RefusesOtherHostsOriginsAndMissingTokens) {
  const HttpAdmissionPolicy policy{true, "vt"};
  HttpRequestFacts r{"/state.json?token=vt", "127.0.0.1:9", "", false};
  EXPECT_EQ(HttpRefusal(r, policy), "");
  r.host = "evil.example:9";
  EXPECT_NE(HttpRefusal(r, policy).find("not this machine"), std::string::npos);
  r.host = "127.0.0.1:9";
  r.target = "/state.json";
  EXPECT_NE(HttpRefusal(r, policy).find("wants its token"), std::string::npos);
  // Scripts hold no data: served without the token.
  r.target = "/viewer.js";
  EXPECT_EQ(HttpRefusal(r, policy), "");
  r = {"/ws?token=vt", "127.0.0.1:9", "http://evil.example", true};
  EXPECT_NE(HttpRefusal(r, policy).find("may not read"), std::string::npos);
  r.origin = "http://127.0.0.1:9";
  EXPECT_EQ(HttpRefusal(r, policy), "");
  // Control characters of a hostile header are escaped in the reason.
  r.host = "a\x1b[31m";
  EXPECT_EQ(HttpRefusal(r, policy).find('\x1b'), std::string::npos);
  // Not on loopback, without a token: any host, any path.
  EXPECT_EQ(HttpRefusal({"/", "anything", "", false}, {false, ""}), "");
}

}  // namespace
}  // namespace trimo
