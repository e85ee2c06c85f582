#include "live_server/bind_endpoint.h"

#include <gtest/gtest.h>

namespace exo::live {
namespace {

TEST(BindEndpoint, ReadsIpv4Ipv6AndPortZero) {
  std::string why;
  auto e = parse_bind_endpoint("127.0.0.1:8765", why);
  ASSERT_TRUE(e) << why;
  EXPECT_EQ(e->address, "127.0.0.1");
  EXPECT_EQ(e->port, 8765);
  e = parse_bind_endpoint("0.0.0.0:0", why);
  ASSERT_TRUE(e) << why;
  EXPECT_EQ(e->port, 0);
  e = parse_bind_endpoint("[::1]:65535", why);
  ASSERT_TRUE(e) << why;
  EXPECT_EQ(e->address, "::1");
  EXPECT_EQ(e->port, 65535);
}

TEST(BindEndpoint, RefusesWhatIsNotAddressColonPortAndSaysWhy) {
  struct Case {
    const char* text;
    const char* says;
  };
  for (const Case c : {Case{"8765", "not ADDRESS:PORT"}, Case{"localhost:8765", "not an IP address"},
                       Case{":8765", "not an IP address"}, Case{"127.0.0.1:", "not a number"},
                       Case{"127.0.0.1:65536", "not a number 0..65535"}, Case{"127.0.0.1:80x", "not a number"},
                       Case{"127.0.0.1:-1", "not a number"}, Case{"300.1.1.1:80", "not an IP address"}}) {
    std::string why;
    EXPECT_FALSE(parse_bind_endpoint(c.text, why)) << c.text;
    EXPECT_NE(why.find(c.says), std::string::npos) << c.text << ": " << why;
  }
}

}  // namespace
}  // namespace exo::live
