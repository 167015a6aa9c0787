#include <algorithm>
#include <array>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "app/live/live_server.h"

namespace app::live {
namespace {

bool Has(const std::vector<std::string>& hosts, const std::string& host) {
  return std::find(hosts.begin(), hosts.end(), host) != hosts.end();
}

// --live-bind on an address that is not loopback keeps the Host check (DNS rebinding): the
// server answers to its address and the machine's own names, never to another site's name.
TEST(LiveHosts, EveryAddressAnswersToItselfAndTheMachinesNamesOnly) {
  std::array<char, 256> name{};
  ASSERT_EQ(::gethostname(name.data(), name.size() - 1), 0);
  std::string own(name.data());
  std::transform(own.begin(), own.end(), own.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  // Addresses as strings only (nothing binds them): RFC 5737 documentation ranges.
  for (const std::string address : {"127.0.0.1", "198.51.100.7", "203.0.113.40"}) {
    const std::vector<std::string> hosts = ServedHosts(address, 8484);
    EXPECT_TRUE(Has(hosts, address + ":8484")) << address;
    EXPECT_TRUE(Has(hosts, "127.0.0.1:8484")) << address;
    EXPECT_TRUE(Has(hosts, "localhost:8484")) << address;
    EXPECT_TRUE(Has(hosts, own + ":8484")) << address << " " << own;
    EXPECT_FALSE(Has(hosts, address)) << "a Host without the port is another origin";
    EXPECT_FALSE(Has(hosts, address + ":80"));
    EXPECT_FALSE(Has(hosts, "attacker.example:8484"));
    EXPECT_FALSE(Has(hosts, ""));
    for (const std::string& h : hosts) {
      EXPECT_EQ(h.substr(h.size() - 5), ":8484") << h;
      EXPECT_TRUE(std::none_of(h.begin(), h.end(), [](unsigned char c) { return std::isupper(c); }))
          << h;
    }
  }
}

}  // namespace
}  // namespace app::live
