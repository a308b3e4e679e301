#include "query/grpc_server.h"

#include <csignal>
#include <cstdio>
#include <iostream>
#include <pthread.h>
#include <stdexcept>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include "indexer/core/parse_number.h"

namespace textile::query {
namespace {

sigset_t TerminationSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

}  // namespace

void BlockTerminationSignals() {
  const sigset_t set = TerminationSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

std::pair<std::string, int> SplitHostPort(const std::string& address) {
  const auto colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw std::invalid_argument("address '" + address + "' is not HOST:PORT");
  const std::string port = address.substr(colon + 1);
  const std::optional<int> p = ParseInt(port);
  if (!p || *p < 0 || *p > 65535)
    throw std::invalid_argument("address '" + address + "': bad port '" + port + "'");
  return {address.substr(0, colon), *p};
}

int ServeUntilSignal(const std::vector<grpc::Service*>& services, const ServeOptions& options,
                     const std::function<void()>& before_drain) {
  const auto [host, port] = SplitHostPort(options.listen);
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int selected_port = 0;
  builder.AddListeningPort(options.listen, grpc::InsecureServerCredentials(), &selected_port);
  builder.SetMaxReceiveMessageSize(options.max_message_bytes);
  builder.SetMaxSendMessageSize(options.max_message_bytes);
  for (grpc::Service* service : services) builder.RegisterService(service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || selected_port == 0) {
    std::cerr << "cannot listen on " << options.listen << "\n";
    return 2;
  }
  auto* health = server->GetHealthCheckService();
  health->SetServingStatus(true);
  for (const std::string& name : options.health_services) health->SetServingStatus(name, true);
  std::cout << "listening on " << host << ":" << selected_port << std::endl;

  // SIGTERM / SIGINT: stop accepting, let the calls in flight finish, return 0.
  const sigset_t set = TerminationSignals();
  int signal = 0;
  sigwait(&set, &signal);
  std::cerr << "signal " << signal << ": draining calls in flight\n";
  health->SetServingStatus(false);
  if (before_drain) before_drain();
  server->Shutdown(std::chrono::system_clock::now() +
                   std::chrono::milliseconds(int64_t(options.drain_s * 1000)));
  server->Wait();
  return 0;
}

}  // namespace textile::query
