#pragma once
// What both gRPC services share: options, the store, metrics, and the guard
// that every handler runs through (token check, counting, exceptions -> status).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>

#include <grpcpp/grpcpp.h>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/server/server.hpp"
#include "mapfw/storage/store.hpp"
#include "metrics.hpp"

namespace mapfw::server {

struct State {
  explicit State(ServerOptions o) : options(std::move(o)), store(options.db_path, {options.store_read_connections}), metrics(store, options.lease_ms) {}
  ServerOptions options;
  storage::Store store;
  CoordinatorMetrics metrics;
  std::atomic<bool> draining{false};  // no new leases (Server::drain); everything else still served
  std::atomic<bool> stopping{false};  // shutting down: long calls (WatchJob) end

  // Sleeps up to `d`, returning early (false) once the coordinator stops or `cancelled()`
  // says the call is gone: a long wait never holds up a shutdown.
  template <class Cancelled>
  bool sleep_for(std::chrono::milliseconds d, Cancelled&& cancelled) {
    const auto until = std::chrono::steady_clock::now() + d;
    std::unique_lock lock(stop_mutex);
    while (!stopping && !cancelled()) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= until) return true;
      // Slices: gRPC's sync API has no callback for a cancelled call, so it is polled.
      stop_cv.wait_for(lock, std::min<std::chrono::steady_clock::duration>(until - now, std::chrono::milliseconds(100)));
    }
    return false;
  }
  void stop() {
    {
      std::lock_guard lock(stop_mutex);
      stopping = true;
    }
    stop_cv.notify_all();
  }
  std::mutex stop_mutex;
  std::condition_variable stop_cv;

  static int64_t now_ms() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
};

// Runs `body` for an authorised call; refuses the others with UNAUTHENTICATED.
template <class Body>
grpc::Status handle(State& state, grpc::ServerContext* context, const char* method, Body&& body) {
  state.metrics.rpc(method);
  if (!proto::token_matches(*context, state.options.token)) {
    state.metrics.unauthenticated(method);  // counted in memory: a refused call writes nothing
    return {grpc::StatusCode::UNAUTHENTICATED, "missing or wrong bearer token"};
  }
  try {
    return body();
  } catch (const WriteError& e) {
    // A full disk: the caller keeps its data and retries (workers back off), nothing is half-stored.
    if (e.is_disk_full()) return {grpc::StatusCode::RESOURCE_EXHAUSTED, std::string(method) + ": " + e.what()};
    return {grpc::StatusCode::INTERNAL, std::string(method) + ": " + e.what()};
  } catch (const std::exception& e) {
    return {grpc::StatusCode::INTERNAL, std::string(method) + ": " + e.what()};
  }
}

}  // namespace mapfw::server
