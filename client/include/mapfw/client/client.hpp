#pragma once
// A blocking client of the coordinator's Jobs service. Every call carries the
// token and a deadline; a failed call throws RpcError with the gRPC code.
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "mapfw/core/exit_code.hpp"
#include "mapfw/proto/security.hpp"
#include "mapfw/v1/service.grpc.pb.h"

namespace mapfw::client {

class RpcError : public std::runtime_error {
 public:
  RpcError(const std::string& what, grpc::StatusCode code) : std::runtime_error(what), code_(code) {}
  grpc::StatusCode code() const { return code_; }

 private:
  grpc::StatusCode code_;
};

// Exit codes of the client commands (docs/service.md): 0 ok, 1 other error,
// 2 usage, 3 coordinator unreachable, 4 token refused, 5 no such job,
// 6 invalid job spec, 7 the job failed or was cancelled.
ExitCode exit_code_for(grpc::StatusCode code);

struct ClientOptions {
  std::string coordinator;  // host:port
  std::string token;
  proto::TlsFiles tls;
  int timeout_ms = 15000;
};

class Client {
 public:
  explicit Client(ClientOptions options);
  v1::SubmitJobReply submit(const v1::JobSpec& spec);
  v1::JobStatus get(int64_t job_id);
  std::vector<v1::JobStatus> list(int limit = 100);
  v1::JobStatus cancel(int64_t job_id);
  // Calls `on_update` for every change until the job ends; returns the last status.
  v1::JobStatus watch(int64_t job_id, int interval_ms, const std::function<void(const v1::JobStatus&)>& on_update);
  std::vector<v1::EpisodeRow> results(int64_t job_id);
  v1::UploadModelReply upload_model(const std::string& path);

 private:
  void prepare(grpc::ClientContext& context, int timeout_ms = 0) const;
  ClientOptions options_;
  std::unique_ptr<v1::Jobs::Stub> stub_;
};

bool job_finished(v1::JobState state);

}  // namespace mapfw::client
