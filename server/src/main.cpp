// bluedart-server: parse the configuration, then serve (see --help).

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "bluedart/server/config.h"
#include "bluedart/server/service.h"

// After the core headers: a macro from the TLS headers httplib pulls in breaks Eigen.
#include <httplib.h>

#ifndef BLUEDART_VERSION
#define BLUEDART_VERSION "unknown"
#endif

namespace {

// --healthcheck: the container's HEALTHCHECK, through our own binary (no curl in the image).
int healthcheck(const bluedart::server::ServerConfig& config) {
  const std::string host =
      (config.host == "0.0.0.0" || config.host == "::") ? "127.0.0.1" : config.host;
  httplib::Client client(host, config.port);
  client.set_connection_timeout(2, 0);
  client.set_read_timeout(2, 0);
  const auto response = client.Get("/healthz");
  if (!response) {
    std::fprintf(stderr, "bluedart-server: healthcheck: cannot reach %s:%d\n", host.c_str(),
                 config.port);
    return 1;
  }
  if (response->status != 200) {
    std::fprintf(stderr, "bluedart-server: healthcheck: /healthz answered %d\n", response->status);
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> args(argv + 1, argv + argc);
    const auto command =
        bluedart::server::parse_command(args, bluedart::server::process_environment());
    if (!command) {
      std::fprintf(stderr, "bluedart-server: %s\n", command.error().c_str());
      return 2;
    }
    if (command->show_help) {
      std::fputs(bluedart::server::usage_text().c_str(), stdout);
      return 0;
    }
    if (command->show_version) {
      std::printf("bluedart-server %s\n", BLUEDART_VERSION);
      return 0;
    }
    if (command->healthcheck) return healthcheck(command->config);
    return bluedart::server::run_until_signalled(command->config);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "bluedart-server: fatal: %s\n", error.what());
    return 1;
  }
}
