#include "mapfw/server/server.hpp"

#include <absl/synchronization/mutex.h>

#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "jobs_service.hpp"
#include "state.hpp"
#include "work_service.hpp"

namespace mapfw::server {

struct Server::Impl {
  explicit Impl(ServerOptions options) : state(std::move(options)), jobs(state), work(state) {}

  State state;
  JobsService jobs;
  WorkService work;
  std::unique_ptr<grpc::Server> server;
  int port = 0;
  std::thread reaper;
  std::mutex mutex;
  std::condition_variable wake;
  bool shut = false;
  // A second caller of shutdown() (the main thread after wait() returned,
  // while a signal thread is still stopping it) waits for the first to finish.
  std::once_flag shutdown_once;

  // Expired leases go back to the queue without waiting for a worker to ask.
  void reap() {
    const auto period = std::chrono::milliseconds(std::max(20, state.options.lease_ms / 4));
    std::unique_lock lock(mutex);
    while (!shut) {
      wake.wait_for(lock, period, [&] { return shut; });
      if (shut) break;
      lock.unlock();
      try {
        state.metrics.leases_expired(state.store.expire_leases(State::now_ms()));
        state.metrics.flush_counters();  // refused calls since the last period, in one write
      } catch (const std::exception&) {
        // A busy (or full) database is retried at the next period.
      }
      lock.lock();
    }
  }
};

Server::Server(ServerOptions options) {
  if (options.token.empty()) throw std::runtime_error("the coordinator needs a token (--token-file or $MAPFW_TOKEN)");
  if (options.lease_ms <= 0 || options.heartbeat_ms <= 0 || options.heartbeat_ms >= options.lease_ms)
    throw std::runtime_error("need 0 < heartbeat interval < lease time");
  // gRPC's locks are absl::Mutex; Debian's absl checks every lock order
  // against a global graph (GraphCycles, a few per cent of a busy coordinator).
  // Lock-order bugs are a development-time concern: switch it off.
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  impl_ = std::make_unique<Impl>(std::move(options));
  auto& o = impl_->state.options;
  // The standard health service, answered by gRPC itself (and outside the
  // token check: Kubernetes' and grpc_health_probe's probes carry no token).
  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  builder.AddListeningPort(o.address, proto::server_credentials(o.tls), &impl_->port);
  // gRPC turns SO_REUSEPORT on by default: a second coordinator on the same port would "listen"
  // too and the kernel would deal the clients out between two databases. A port in use is an error.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.SetMaxReceiveMessageSize(o.max_message_bytes);
  builder.SetMaxSendMessageSize(64 << 20);
  builder.RegisterService(&impl_->jobs);
  builder.RegisterService(&impl_->work);
  // Keep enough polling threads for a fleet of workers: with gRPC's default of
  // at most 2 idle pollers, every burst of concurrent calls created and tore
  // down threads (a tenth of the coordinator's time under 16 workers).
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MIN_POLLERS, 2);
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, 32);
  impl_->server = builder.BuildAndStart();
  if (!impl_->server || impl_->port == 0)
    throw std::runtime_error("cannot listen on " + o.address + " (is the port in use, by another coordinator?)");
  if (auto* health = impl_->server->GetHealthCheckService()) health->SetServingStatus(true);
  if (!o.metrics_address.empty()) {
    try {
      impl_->state.metrics.serve(o.metrics_address, o.metrics_token);
    } catch (const std::exception& e) {  // CivetServer's words are "null context when constructing CivetServer"
      impl_->server->Shutdown();
      throw std::runtime_error("cannot serve metrics on " + o.metrics_address +
                               " (is the port in use, by another coordinator?): " + e.what());
    }
  }
  impl_->reaper = std::thread([this] { impl_->reap(); });
}

Server::~Server() { shutdown(); }

int Server::port() const { return impl_->port; }
int Server::metrics_port() const { return impl_->state.metrics.port(); }

void Server::wait() { impl_->server->Wait(); }

void Server::drain() {
  // LeaseShard hands out nothing once `draining` is set; the rest keeps working.
  if (impl_->state.draining.exchange(true)) return;
  if (auto* health = impl_->server->GetHealthCheckService()) health->SetServingStatus(false);
}

bool Server::draining() const { return impl_->state.draining; }

void Server::shutdown() {
  std::call_once(impl_->shutdown_once, [this] {
    {
      std::lock_guard lock(impl_->mutex);
      impl_->shut = true;
    }
    drain();
    impl_->state.stop();  // ends waits such as WatchJob's at once
    impl_->wake.notify_all();
    impl_->server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
    if (impl_->reaper.joinable()) impl_->reaper.join();
    try {
      impl_->state.metrics.flush_counters();
    } catch (const std::exception&) {
      // A full disk at shutdown loses only these counts, never results.
    }
  });
}

}  // namespace mapfw::server
