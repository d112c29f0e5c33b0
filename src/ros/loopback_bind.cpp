// libpcc_loopback: listening sockets of the lab's ROS processes on loopback only (docs/ros.md, "Who can
// reach the lab").
//
// ROS 1 has no authentication: whoever reaches a node's XML-RPC port can call its services or shut it
// down. The master and rospy bind the address ROS_HOSTNAME / ROS_IP name, but roscpp's XML-RPC and
// TCPROS servers (pcc_sim_node, rosout) always bind the wildcard address 0.0.0.0 and have no setting for
// it. This library defines bind(2): a bind to the IPv4 or IPv6 wildcard address becomes a bind to the
// loopback address, unless the lab is told to listen elsewhere; every other bind passes unchanged.
//
//  - pcc_sim_node links it (it comes before libc in the lookup order, so roscpp's bind calls land here);
//  - any other process gets it with LD_PRELOAD: `rosrun pcc_lab loopback CMD...` (scripts/loopback),
//    which scripts/run_main.sh and scripts/run_campaign.py use, so rosout and the master listen on
//    loopback too.
//
// The advertised name decides, in ROS's order (ROS_HOSTNAME, ROS_IP, the host name): when it resolves to
// loopback addresses only (localhost, as the launch files set; 127.0.1.1, Debian's host name), wildcard
// binds go to that address; when it reaches other machines (a lab on several machines, docs/ros.md) or
// PCC_LAB_LISTEN=all, nothing is rewritten. PCC_LAB_LISTEN=loopback forces 127.0.0.1.
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace {

bool is_loopback_v4(in_addr a) { return (ntohl(a.s_addr) >> 24) == 127; }

/// What the lab's processes advertise, in ROS's own order (roscpp determineHost, rospy
/// get_address_override): ROS_HOSTNAME, else ROS_IP, else this machine's host name.
std::string advertised_host() {
  for (const char* var : {"ROS_HOSTNAME", "ROS_IP"}) {
    const char* v = std::getenv(var);
    if (v && *v) return v;
  }
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) == 0) return name;
  return "";
}

/// The loopback IPv4 address to bind instead of 0.0.0.0, or 0 (s_addr) for no rewrite: the address the
/// advertised name resolves to when that is a loopback address (localhost -> 127.0.0.1; Debian's host name
/// -> 127.0.1.1), so the processes stay reachable at the address they advertise and from nowhere else.
/// PCC_LAB_LISTEN=all: no rewrite; PCC_LAB_LISTEN=loopback: 127.0.0.1 whatever is advertised.
in_addr loopback_target() {
  in_addr none{};
  none.s_addr = 0;
  const char* listen = std::getenv("PCC_LAB_LISTEN");
  if (listen && std::strcmp(listen, "all") == 0) return none;
  in_addr lo{};
  lo.s_addr = htonl(INADDR_LOOPBACK);
  if (listen && std::strcmp(listen, "loopback") == 0) return lo;
  const std::string host = advertised_host();
  if (host.empty()) return none;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res) return none;
  in_addr target = none;
  bool all_loopback = true;
  for (addrinfo* r = res; r; r = r->ai_next) {
    const in_addr a = reinterpret_cast<const sockaddr_in*>(r->ai_addr)->sin_addr;
    if (!is_loopback_v4(a)) all_loopback = false;
    else if (target.s_addr == 0) target = a;
  }
  freeaddrinfo(res);
  return all_loopback ? target : none;  // a name that reaches other machines: they are meant to connect
}

int raw_bind(int fd, const sockaddr* addr, socklen_t len) {
  return static_cast<int>(syscall(SYS_bind, fd, addr, len));
}

}  // namespace

namespace {
thread_local bool g_in_init = false;  // a bind made by getaddrinfo itself while the target is decided
}  // namespace

/// s_addr of the loopback address wildcard binds go to (0: no rewrite), decided once per process.
extern "C" unsigned pcc_loopback_target() noexcept {
  if (g_in_init) return 0;
  static const unsigned t = [] {
    g_in_init = true;
    const unsigned v = loopback_target().s_addr;
    g_in_init = false;
    return v;
  }();
  return t;
}

extern "C" int pcc_loopback_active() noexcept { return pcc_loopback_target() != 0 ? 1 : 0; }

extern "C" int bind(int fd, const sockaddr* addr, socklen_t len) noexcept {
  if (addr && pcc_loopback_active()) {
    if (addr->sa_family == AF_INET && len >= static_cast<socklen_t>(sizeof(sockaddr_in))) {
      sockaddr_in a;
      std::memcpy(&a, addr, sizeof a);
      if (a.sin_addr.s_addr == htonl(INADDR_ANY)) {
        a.sin_addr.s_addr = pcc_loopback_target();
        return raw_bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
      }
    } else if (addr->sa_family == AF_INET6 && len >= static_cast<socklen_t>(sizeof(sockaddr_in6))) {
      sockaddr_in6 a;
      std::memcpy(&a, addr, sizeof a);
      if (std::memcmp(&a.sin6_addr, &in6addr_any, sizeof(in6_addr)) == 0) {
        a.sin6_addr = in6addr_loopback;
        return raw_bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
      }
    }
  }
  return raw_bind(fd, addr, len);
}
