#pragma once
// A probe of a coordinator's standard health service (grpc.health.v1): what
// `mapfw health` and the Kubernetes probes ask. Needs no token.
#include <string>

#include <grpcpp/grpcpp.h>

#include "mapfw/proto/security.hpp"

namespace mapfw::client {

struct HealthAnswer {
  grpc::Status status;     // the call itself (UNAVAILABLE: nothing listening)
  std::string serving;     // "SERVING", "NOT_SERVING", "UNKNOWN", ... when the call succeeded
  bool ok() const { return status.ok() && serving == "SERVING"; }
};

// One Check call for the whole server ("" service), bounded by timeout_ms.
HealthAnswer check_health(const std::string& address, const proto::TlsFiles& tls, int timeout_ms);

}  // namespace mapfw::client
