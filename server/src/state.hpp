#pragma once
// What both gRPC services share: options, the store, metrics, and the guard
// that every handler runs through (token check, counting, exceptions -> status).
#include <atomic>
#include <chrono>
#include <exception>

#include <grpcpp/grpcpp.h>

#include "mapfw/server/server.hpp"
#include "mapfw/storage/store.hpp"
#include "metrics.hpp"

namespace mapfw::server {

struct State {
  explicit State(ServerOptions o) : options(std::move(o)), store(options.db_path), metrics(store, options.lease_ms) {}
  ServerOptions options;
  storage::Store store;
  CoordinatorMetrics metrics;
  std::atomic<bool> draining{false};  // no new leases (Server::drain); everything else still served
  std::atomic<bool> stopping{false};  // shutting down: long calls (WatchJob) end

  static int64_t now_ms() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
};

// Runs `body` for an authorised call; refuses the others with UNAUTHENTICATED.
template <class Body>
grpc::Status handle(State& state, grpc::ServerContext* context, const char* method, Body&& body) {
  state.metrics.rpc(method);
  if (!service::token_matches(*context, state.options.token)) {
    state.metrics.unauthenticated(method);
    return {grpc::StatusCode::UNAUTHENTICATED, "missing or wrong bearer token"};
  }
  try {
    return body();
  } catch (const std::exception& e) {
    return {grpc::StatusCode::INTERNAL, std::string(method) + ": " + e.what()};
  }
}

}  // namespace mapfw::server
