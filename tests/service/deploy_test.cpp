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

#include "mapfw/client/client.hpp"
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
    EXPECT_EQ(flag_value(command, "--token-file"), "/run/secrets/mapfw_token") << name;
    for (const auto& arg : command) EXPECT_NE(arg.as<std::string>(), "--token") << "token on a command line";
    EXPECT_EQ(services[name]["build"]["dockerfile"].as<std::string>(), "deploy/Dockerfile");
  }
  EXPECT_TRUE(compose["secrets"]["mapfw_token"]["file"]);
  // The coordinator's health check is the health subcommand on its own gRPC port; workers wait for it.
  const YAML::Node check = services["coordinator"]["healthcheck"]["test"];
  ASSERT_TRUE(check) << "the coordinator needs a health check";
  EXPECT_EQ(check[0].as<std::string>(), "CMD");
  EXPECT_EQ(check[1].as<std::string>(), "/usr/local/bin/mapfw");
  EXPECT_EQ(check[2].as<std::string>(), "health");
  EXPECT_EQ(flag_value(check, "--coordinator"), "127.0.0.1:" + flag_value(services["coordinator"]["command"], "--port"));
  EXPECT_EQ(worker["depends_on"]["coordinator"]["condition"].as<std::string>(), "service_healthy");
  EXPECT_TRUE(std::filesystem::exists(kSource + "/deploy/Dockerfile"));

  const YAML::Node prometheus = YAML::LoadFile(kSource + "/deploy/prometheus.yml");
  const std::string target = prometheus["scrape_configs"][0]["static_configs"][0]["targets"][0].as<std::string>();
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
  for (const auto& panel : dashboard["panels"])
    for (const auto& target : panel["targets"]) {
      const std::string expr = target["expr"];
      for (std::sregex_iterator it(expr.begin(), expr.end(), metric), end; it != end; ++it) used.insert(it->str());
    }
  ASSERT_GE(used.size(), 6u);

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
  const std::string scrape = mapfw::test::http_get(server.metrics_port());
  worker.stop();
  t.join();
  // A sample line (not just a HELP line) for each plotted metric.
  for (const auto& name : used) EXPECT_NE(scrape.find("\n" + name), std::string::npos) << name << " is not exposed";
}

}  // namespace
