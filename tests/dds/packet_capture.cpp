// packet_capture IFACE OUT: writes every frame seen on network interface IFACE (both
// directions) to OUT, back to back, until SIGINT or SIGTERM; then prints the number of
// frames and bytes. An AF_PACKET raw socket, so it needs CAP_NET_RAW (the namespaced
// security test runs it as root inside its namespace). Prints "capturing" once the socket
// is bound, so a caller can wait for it before sending.
#include <arpa/inet.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <vector>

namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void OnStop(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: packet_capture IFACE OUT\n");
    return 2;
  }
  const unsigned index = if_nametoindex(argv[1]);
  if (index == 0) {
    std::fprintf(stderr, "packet_capture: no interface '%s': %s\n", argv[1], std::strerror(errno));
    return 1;
  }
  const int fd = socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
  if (fd < 0) {
    std::fprintf(stderr, "packet_capture: socket(AF_PACKET): %s\n", std::strerror(errno));
    return 1;
  }
  sockaddr_ll address{};
  address.sll_family = AF_PACKET;
  address.sll_protocol = htons(ETH_P_ALL);
  address.sll_ifindex = static_cast<int>(index);
  if (bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    std::fprintf(stderr, "packet_capture: bind to %s: %s\n", argv[1], std::strerror(errno));
    return 1;
  }
  std::FILE* out = std::fopen(argv[2], "wb");
  if (out == nullptr) {
    std::fprintf(stderr, "packet_capture: cannot write %s: %s\n", argv[2], std::strerror(errno));
    return 1;
  }
  std::signal(SIGINT, OnStop);
  std::signal(SIGTERM, OnStop);
  std::printf("capturing\n");
  std::fflush(stdout);
  std::vector<unsigned char> frame(1 << 16);
  long long frames = 0;
  long long bytes = 0;
  while (g_stop == 0) {
    pollfd ready{fd, POLLIN, 0};
    if (poll(&ready, 1, 100) <= 0) continue;
    const ssize_t n = recv(fd, frame.data(), frame.size(), 0);
    if (n <= 0) continue;
    std::fwrite(frame.data(), 1, static_cast<std::size_t>(n), out);
    ++frames;
    bytes += n;
  }
  std::fclose(out);
  close(fd);
  std::printf("%lld frames, %lld bytes\n", frames, bytes);
  return 0;
}
