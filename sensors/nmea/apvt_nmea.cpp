// apvt-nmea: the node's solutions (APVT_PVT) as NMEA 0183 sentences (nmea.hpp) on a TCP port,
// the way gpsd, maps and loggers take a receiver's fix, and/or appended to a file.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "apvt/pvt_t.hpp"
#include "common.hpp"
#include "nmea.hpp"

namespace {

int g_stop_pipe[2] = {-1, -1};

void on_signal(int) {
  const char b = 1;
  const ssize_t r = write(g_stop_pipe[1], &b, 1);
  (void)r;
}

void usage(FILE *f) {
  std::fprintf(f,
               "usage: apvt-nmea [--tcp-port P [--bind ADDR]] [--file F] [--config FILE.ini]\n"
               "                 [--lcm-url URL] [--quiet]\n"
               "  Each solution on Node.channel_pvt (APVT_PVT) as GGA, RMC, GSA, GST and GSV\n"
               "  sentences (README \"NMEA out\"): served to every client of TCP port P (bound to\n"
               "  ADDR, default 127.0.0.1; gpsd reads it as tcp://HOST:P) and/or appended to F.\n"
               "  A client that does not keep up is dropped.\n");
}

struct Server {
  int listen_fd = -1;
  std::vector<int> clients;
  long dropped = 0;

  void accept_all() {
    for (;;) {
      const int fd = accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK);
      if (fd < 0) return;
      clients.push_back(fd);
    }
  }
  void send_all(const std::string &text) {
    for (size_t i = 0; i < clients.size();) {
      const ssize_t n = send(clients[i], text.data(), text.size(), MSG_NOSIGNAL);
      // A short write leaves a partial sentence: drop the client rather than corrupt its stream.
      if (n != static_cast<ssize_t>(text.size())) {
        close(clients[i]);
        clients.erase(clients.begin() + static_cast<long>(i));
        ++dropped;
        continue;
      }
      ++i;
    }
  }
};

struct Handler {
  Server *server = nullptr;
  FILE *file = nullptr;
  long solutions = 0, rejected = 0;
  void on_pvt(const lcm::ReceiveBuffer *rb, const std::string &) {
    apvt::pvt_t p;
    if (p.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0 ||
        p.version != apvt::pvt_t::VERSION) {
      ++rejected;
      return;
    }
    std::string text;
    for (const std::string &s : apvt_nmea::sentences(p)) text += s;
    if (server) server->send_all(text);
    if (file) {
      std::fputs(text.c_str(), file);
      std::fflush(file);
    }
    ++solutions;
  }
  // What LCM calls, with the handler as context: its member-function subscribe is miscompiled
  // by GCC 12 under -fsanitize=vptr (see apvt_bus::LcmBinding::on_message).
  static void dispatch(const lcm::ReceiveBuffer *rb, const std::string &channel, Handler *self) {
    self->on_pvt(rb, channel);
  }
};

}  // namespace

int main(int argc, char **argv) {
  std::string url, config, file, bind_addr = "127.0.0.1";
  int port = -1;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help" || k == "-h") {
      usage(stdout);
      return 0;
    } else if (k == "--quiet") {
      quiet = true;
    } else if (i + 1 < argc && (k == "--tcp-port" || k == "--file" || k == "--config" ||
                                k == "--lcm-url" || k == "--bind")) {
      const std::string v = argv[++i];
      if (k == "--tcp-port") {
        port = std::atoi(v.c_str());
        if (port < 1 || port > 65535) {
          std::fprintf(stderr, "apvt-nmea: --tcp-port: '%s' is not a port\n", v.c_str());
          return 2;
        }
      } else {
        (k == "--file" ? file : k == "--config" ? config : k == "--bind" ? bind_addr : url) = v;
      }
    } else {
      std::fprintf(stderr, "apvt-nmea: unknown option or missing value: '%s'\n", k.c_str());
      usage(stderr);
      return 2;
    }
  }
  if (port < 0 && file.empty()) {
    std::fprintf(stderr, "apvt-nmea: give --tcp-port, --file or both\n");
    return 2;
  }
  apvt_config cfg;
  apvt_config_default(&cfg);
  apvt_bus::BusConfig bus;
  if (!apvt_sensors::load_tool_config("apvt-nmea", config, cfg, bus)) return 2;

  Server server;
  Handler h;
  if (port > 0) {
    server.listen_fd = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0);
    const int one = 1;
    setsockopt(server.listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a;
    std::memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    if (inet_pton(AF_INET, bind_addr.c_str(), &a.sin_addr) != 1 ||
        bind(server.listen_fd, reinterpret_cast<sockaddr *>(&a), sizeof a) != 0 ||
        listen(server.listen_fd, 8) != 0) {
      std::fprintf(stderr, "apvt-nmea: cannot listen on %s:%d: %s\n", bind_addr.c_str(), port,
                   std::strerror(errno));
      return 1;
    }
    h.server = &server;
  }
  if (!file.empty()) {
    h.file = std::fopen(file.c_str(), "a");
    if (!h.file) {
      std::fprintf(stderr, "apvt-nmea: cannot open %s: %s\n", file.c_str(), std::strerror(errno));
      return 1;
    }
  }
  auto lcm = apvt_sensors::open_lcm("apvt-nmea", url);
  if (!lcm) return 1;
  lcm->subscribeFunction(bus.channels.pvt, &Handler::dispatch, &h);

  if (pipe(g_stop_pipe) != 0) return 1;
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  if (!quiet)
    std::fprintf(stderr, "apvt-nmea: %s -> %s%s%s\n", bus.channels.pvt.c_str(),
                 port > 0 ? ("tcp " + bind_addr + ":" + std::to_string(port)).c_str() : "",
                 port > 0 && !file.empty() ? ", " : "", file.c_str());
  for (;;) {
    pollfd fds[3] = {
        {lcm->getFileno(), POLLIN, 0}, {g_stop_pipe[0], POLLIN, 0}, {server.listen_fd, POLLIN, 0}};
    const int r = poll(fds, server.listen_fd >= 0 ? 3 : 2, 1000);
    if (r < 0 && errno != EINTR) break;
    if (r <= 0) continue;
    if (fds[1].revents & POLLIN) break;
    if (server.listen_fd >= 0 && (fds[2].revents & POLLIN)) server.accept_all();
    if ((fds[0].revents & POLLIN) && lcm->handleTimeout(0) < 0) break;
  }
  if (h.file) std::fclose(h.file);
  for (int fd : server.clients) close(fd);
  if (!quiet)
    std::fprintf(stderr,
                 "apvt-nmea: %ld solutions written, %ld messages refused, %ld clients dropped\n",
                 h.solutions, h.rejected, server.dropped);
  return 0;
}
