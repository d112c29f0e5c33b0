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
// Listening everywhere ("told otherwise"): PCC_LAB_LISTEN=all, or ROS_IP / ROS_HOSTNAME naming an address
// or host other than loopback (a lab on several machines, docs/ros.md). Without ROS_IP and ROS_HOSTNAME
// the lab listens on loopback, as the launch files (ROS_HOSTNAME=localhost) advertise.
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace {

bool is_loopback_name(const std::string& s) {
  return s == "localhost" || s == "::1" || s.rfind("127.", 0) == 0 || s.rfind("localhost.", 0) == 0;
}

// decided once per process, from the environment at the first bind
bool loopback_only() {
  const char* listen = std::getenv("PCC_LAB_LISTEN");
  if (listen && std::strcmp(listen, "all") == 0) return false;
  if (listen && std::strcmp(listen, "loopback") == 0) return true;
  // ROS's own order: ROS_IP wins over ROS_HOSTNAME
  for (const char* var : {"ROS_IP", "ROS_HOSTNAME"}) {
    const char* v = std::getenv(var);
    if (v && *v) return is_loopback_name(v);
  }
  return true;
}

int raw_bind(int fd, const sockaddr* addr, socklen_t len) {
  return static_cast<int>(syscall(SYS_bind, fd, addr, len));
}

}  // namespace

extern "C" int pcc_loopback_active() noexcept {
  static const bool on = loopback_only();
  return on ? 1 : 0;
}

extern "C" int bind(int fd, const sockaddr* addr, socklen_t len) noexcept {
  if (addr && pcc_loopback_active()) {
    if (addr->sa_family == AF_INET && len >= static_cast<socklen_t>(sizeof(sockaddr_in))) {
      sockaddr_in a;
      std::memcpy(&a, addr, sizeof a);
      if (a.sin_addr.s_addr == htonl(INADDR_ANY)) {
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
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
