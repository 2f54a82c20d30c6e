#pragma once
// Helpers of the service tests: a job spec on generated maps, loopback HTTP
// scrapes, and row comparison that ignores wall time.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "mapfw/eval/solver_registry.hpp"
#include "mapfw/v1/service.pb.h"

namespace mapfw::test {

// The decentralised expert when the eval registry has it (solvers layer), else the greedy baseline.
inline std::string stepwise_solver() { return eval::solver_exists("pibt") ? "pibt" : "greedy"; }

inline v1::JobSpec generated_job(const std::string& family, int maps, std::vector<int> agents, int seeds,
                                 std::vector<std::string> solvers, int shard_size) {
  v1::JobSpec spec;
  spec.set_kind(v1::EVAL);
  spec.set_name("test");
  auto* g = spec.mutable_instances()->mutable_generated();
  g->set_family(family);
  g->set_count(maps);
  for (int a : agents) spec.add_agents(a);
  for (int s = 0; s < seeds; ++s) spec.add_seeds(static_cast<uint64_t>(s));
  for (const auto& s : solvers) spec.add_solvers()->set_name(s);
  spec.set_horizon(64);
  spec.set_shard_size(shard_size);
  return spec;
}

// GET http://127.0.0.1:port/path over a plain socket (bounded by the server closing).
inline std::string http_get(int port, const std::string& path = "/metrics") {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    close(fd);
    return "";
  }
  const std::string request = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
  if (write(fd, request.data(), request.size()) < 0) {
    close(fd);
    return "";
  }
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = read(fd, buf, sizeof(buf))) > 0) out.append(buf, static_cast<size_t>(n));
  close(fd);
  return out;
}

// Everything a row says about an episode except how long it took.
inline std::string outcome(const v1::EpisodeRow& r) {
  return std::to_string(r.episode_index()) + " " + r.solver() + " " + r.map_name() + " " + r.map_hash() + " " +
         std::to_string(r.agents()) + " " + std::to_string(r.seed()) + " csr=" + std::to_string(r.csr()) +
         " isr=" + std::to_string(r.isr()) + " soc=" + std::to_string(r.soc()) + " mk=" + std::to_string(r.makespan()) +
         " steps=" + std::to_string(r.steps());
}

inline std::vector<std::string> outcomes(const std::vector<v1::EpisodeRow>& rows) {
  std::vector<std::string> out;
  for (const auto& r : rows) out.push_back(outcome(r));
  return out;
}

}  // namespace mapfw::test
