// The deploy files parse and agree with the code: compose services, worker
// scalability, secrets instead of tokens on command lines, the Prometheus
// target, and every metric the Grafana dashboard plots is one the coordinator
// really exposes (scraped from a live coordinator that ran a small job).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "mapfw/client/client.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/proto/security.hpp"
#include "mapfw/v1/service.grpc.pb.h"
#include "mapfw/server/server.hpp"
#include "mapfw/worker/worker.hpp"
#include "eventually.hpp"
#include "process.hpp"
#include "service_test_util.hpp"

namespace {

const std::string kSource = MAPFW_SOURCE_DIR;

std::string flag_value(const YAML::Node& command, const std::string& flag) {
  for (size_t i = 0; i + 1 < command.size(); ++i)
    if (command[i].as<std::string>() == flag) return command[i + 1].as<std::string>();
  return "";
}

TEST(Deploy, ComposeFileDescribesAScalableStackWithSecrets) {
  const YAML::Node compose = YAML::LoadFile(kSource + "/docker-compose.yml");
  const YAML::Node services = compose["services"];
  for (const char* name : {"coordinator", "worker", "prometheus", "grafana"}) EXPECT_TRUE(services[name]) << name;
  const YAML::Node worker = services["worker"];
  EXPECT_FALSE(worker["container_name"]) << "a named container cannot be scaled";
  EXPECT_FALSE(worker["ports"]) << "host ports would collide when scaled";
  EXPECT_EQ(worker["command"][0].as<std::string>(), "work");
  EXPECT_EQ(flag_value(worker["command"], "--coordinator"), "coordinator:50051");
  for (const char* name : {"coordinator", "worker"}) {
    const YAML::Node command = services[name]["command"];
    // The entrypoint's copy of the secret, readable by the image's user (deploy/entrypoint.sh).
    EXPECT_EQ(flag_value(command, "--token-file"), "/run/mapfw/mapfw_token") << name;
    for (const auto& arg : command) EXPECT_NE(arg.as<std::string>(), "--token") << "token on a command line";
    EXPECT_EQ(services[name]["build"]["dockerfile"].as<std::string>(), "deploy/Dockerfile");
  }
  EXPECT_TRUE(compose["secrets"]["mapfw_token"]["file"]);
  EXPECT_TRUE(compose["secrets"]["mapfw_metrics_token"]["file"]);
  // /metrics beyond loopback only behind its token.
  const YAML::Node serve = services["coordinator"]["command"];
  EXPECT_EQ(flag_value(serve, "--metrics-bind"), "0.0.0.0");
  EXPECT_EQ(flag_value(serve, "--metrics-token-file"), "/run/mapfw/mapfw_metrics_token");
  // The coordinator's health check is the health subcommand on its own gRPC port; workers wait for it.
  const YAML::Node check = services["coordinator"]["healthcheck"]["test"];
  ASSERT_TRUE(check) << "the coordinator needs a health check";
  EXPECT_EQ(check[0].as<std::string>(), "CMD");
  EXPECT_EQ(check[1].as<std::string>(), "/usr/local/bin/mapfw");
  EXPECT_EQ(check[2].as<std::string>(), "health");
  EXPECT_EQ(flag_value(check, "--coordinator"), "127.0.0.1:" + flag_value(services["coordinator"]["command"], "--port"));
  EXPECT_EQ(worker["depends_on"]["coordinator"]["condition"].as<std::string>(), "service_healthy");
  EXPECT_TRUE(std::filesystem::exists(kSource + "/deploy/Dockerfile"));

  const YAML::Node prometheus = YAML::LoadFile(kSource + "/deploy/prometheus/prometheus.yml");
  const std::string target = prometheus["scrape_configs"][0]["static_configs"][0]["targets"][0].as<std::string>();
  EXPECT_EQ(prometheus["scrape_configs"][0]["basic_auth"]["password_file"].as<std::string>(), "/run/secrets/mapfw_metrics_token");
  EXPECT_EQ(target, "coordinator:" + flag_value(services["coordinator"]["command"], "--metrics-port"));
  const YAML::Node ds = YAML::LoadFile(kSource + "/deploy/grafana/provisioning/datasources/prometheus.yml");
  EXPECT_EQ(ds["datasources"][0]["url"].as<std::string>(), "http://prometheus:9090");
  const YAML::Node boards = YAML::LoadFile(kSource + "/deploy/grafana/provisioning/dashboards/mapfw.yml");
  EXPECT_EQ(boards["providers"][0]["options"]["path"].as<std::string>(), "/var/lib/grafana/dashboards");
}

TEST(Deploy, DashboardPlotsOnlyMetricsTheCoordinatorExposes) {
  std::ifstream in(kSource + "/deploy/grafana/dashboards/mapfw.json");
  const auto dashboard = nlohmann::json::parse(in);
  std::set<std::string> used;
  const std::regex metric("mapfw_[a-z_]+");
  // Label names (`mapfw_job`) stand in selectors and by-clauses: drop both before looking for metric names.
  const std::regex labels(R"(\{[^}]*\}|by \([^)]*\))");
  for (const auto& panel : dashboard["panels"])
    for (const auto& target : panel["targets"]) {
      const std::string expr = std::regex_replace(target["expr"].get<std::string>(), labels, "");
      for (std::sregex_iterator it(expr.begin(), expr.end(), metric), end; it != end; ++it) used.insert(it->str());
    }
  ASSERT_GE(used.size(), 6u);
  EXPECT_FALSE(used.count("mapfw_job"));

  // A live coordinator with one finished job, so every labelled series exists.
  const auto dir = mapfw::test::scratch_dir("deploy-metrics");
  mapfw::server::ServerOptions o;
  o.db_path = (dir / "c.sqlite").string();
  o.metrics_address = "127.0.0.1:0";
  o.token = "t";
  o.lease_ms = 2000;
  o.heartbeat_ms = 200;
  mapfw::server::Server server(o);
  const std::string address = "127.0.0.1:" + std::to_string(server.port());
  mapfw::client::Client client({address, "t", {}, 10000});
  const auto job = client.submit(mapfw::test::generated_job("random", 1, {4}, 2, {"greedy"}, 2)).job_id();
  mapfw::worker::WorkerOptions wo;
  wo.coordinator = address;
  wo.token = "t";
  wo.cache_dir = (dir / "cache").string();
  mapfw::worker::Worker worker(wo);
  std::thread t([&] { worker.run(); });
  mapfw::test::eventually([&] { return mapfw::client::job_finished(client.get(job).state()); }, mapfw::test::kHangGuard,
                          std::chrono::milliseconds(50));
  try {
    mapfw::client::Client({address, "wrong", {}, 10000}).list();  // one refused call, for the refusal counter
  } catch (const mapfw::client::RpcError&) {
  }
  worker.stop();
  t.join();
  // A second job with one shard held by a worker that never answers, so the lease series exist.
  const auto held = client.submit(mapfw::test::generated_job("random", 1, {4}, 1, {"greedy"}, 1)).job_id();
  auto work = mapfw::v1::Work::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  int64_t holder = 0;
  {
    grpc::ClientContext c;
    mapfw::proto::prepare_call(c, "t", std::chrono::seconds(10));
    mapfw::v1::RegisterRequest req;
    req.set_name("holder");
    req.set_protocol_version(mapfw::proto::kProtocolVersion);
    mapfw::v1::RegisterReply reply;
    ASSERT_TRUE(work->Register(&c, req, &reply).ok());
    holder = reply.worker_id();
  }
  {
    grpc::ClientContext c;
    mapfw::proto::prepare_call(c, "t", std::chrono::seconds(10));
    mapfw::v1::LeaseRequest req;
    req.set_worker_id(holder);
    mapfw::v1::LeaseReply reply;
    ASSERT_TRUE(work->LeaseShard(&c, req, &reply).ok());
    ASSERT_TRUE(reply.has_shard());
    ASSERT_EQ(reply.lease().shard().job_id(), held);
  }
  const std::string scrape = mapfw::test::http_get(server.metrics_port());
  // A sample line (not just a HELP line) for each plotted metric.
  for (const auto& name : used) EXPECT_NE(scrape.find("\n" + name), std::string::npos) << name << " is not exposed";
  // The labels the dashboard filters on, with the values of these jobs.
  const std::string j = std::to_string(job), h = std::to_string(held), w = std::to_string(holder);
  EXPECT_NE(scrape.find("mapfw_episodes{mapfw_job=\"" + j + "\",family=\"random\",solver=\"greedy\",model=\"none\",agents=\"4\""),
            std::string::npos) << scrape;
  EXPECT_NE(scrape.find("mapfw_leases{mapfw_job=\"" + h + "\",worker=\"" + w + "\"} 1"), std::string::npos) << scrape;
  EXPECT_NE(scrape.find("mapfw_lease_age_seconds{mapfw_job=\"" + h + "\",worker=\"" + w + "\"}"), std::string::npos);
  EXPECT_EQ(scrape.find("{job="), std::string::npos) << "a `job` label collides with Prometheus's target label";
}

}  // namespace
