#include "mapfw/client/health.hpp"

#include <chrono>

#include "grpc/health/v1/health.grpc.pb.h"

namespace mapfw::client {

HealthAnswer check_health(const std::string& address, const proto::TlsFiles& tls, int timeout_ms) {
  namespace h = grpc::health::v1;
  auto stub = h::Health::NewStub(proto::make_channel(address, tls));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(timeout_ms));
  h::HealthCheckRequest request;
  h::HealthCheckResponse reply;
  HealthAnswer answer;
  answer.status = stub->Check(&context, request, &reply);
  if (answer.status.ok()) answer.serving = h::HealthCheckResponse::ServingStatus_Name(reply.status());
  return answer;
}

}  // namespace mapfw::client
