// deploy/k8s agrees with the code: the kustomize base and its TLS overlay are
// rendered (by a small renderer of the features they use, cross-checked with
// `kubectl kustomize` where one is installed), every image, port, path, user,
// secret name and selector is checked against the Dockerfile, the compose file
// and docs/deploy.md, and the containers' own command lines are run for real:
// `mapfw serve` with the coordinator's args (paths and ports mapped to a
// scratch folder and loopback), the probes' `mapfw health` against it, and
// `mapfw work` with the workers' args, plain and with TLS.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include "cli_runner.hpp"
#include "process.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kSource = MAPFW_SOURCE_DIR;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// --- a renderer of the kustomize features deploy/k8s uses (and nothing else) ---

// The node a JSON pointer names (creating nothing); "-" is one past a sequence's end.
YAML::Node walk(YAML::Node root, const std::string& pointer, std::string& last) {
  std::vector<std::string> tokens;
  for (size_t at = 1; at <= pointer.size();) {
    const size_t next = pointer.find('/', at);
    tokens.push_back(pointer.substr(at, next == std::string::npos ? std::string::npos : next - at));
    at = next == std::string::npos ? pointer.size() + 1 : next + 1;
  }
  if (tokens.empty()) throw std::runtime_error("empty patch path");
  last = tokens.back();
  YAML::Node cur = root;
  for (size_t i = 0; i + 1 < tokens.size(); ++i) {
    YAML::Node next = cur.IsSequence() ? cur[std::stoul(tokens[i])] : cur[tokens[i]];
    if (!next.IsDefined() || next.IsNull()) throw std::runtime_error("patch path " + pointer + ": no " + tokens[i]);
    cur.reset(next);
  }
  return cur;
}

void apply_json6902(YAML::Node doc, const YAML::Node& ops, const std::string& where) {
  for (const auto& op : ops) {
    const std::string kind = op["op"].as<std::string>(), path = op["path"].as<std::string>();
    std::string last;
    YAML::Node parent = walk(doc, path, last);
    if (kind == "add" && parent.IsSequence() && last == "-") {
      parent.push_back(YAML::Clone(op["value"]));
    } else if ((kind == "add" || kind == "replace") && parent.IsMap()) {
      if (kind == "replace" && !parent[last]) throw std::runtime_error(where + ": replace of missing " + path);
      parent[last] = YAML::Clone(op["value"]);
    } else {
      throw std::runtime_error(where + ": unsupported patch op " + kind + " " + path);
    }
  }
}

std::string id_of(const YAML::Node& doc) {
  return doc["kind"].as<std::string>() + "/" + doc["metadata"]["name"].as<std::string>();
}

// Renders a kustomization folder: resources (files or folders), `labels`
// (metadata only), `patches` (JSON 6902 files with a kind/name target).
std::vector<YAML::Node> render(const fs::path& dir) {
  const YAML::Node k = YAML::LoadFile((dir / "kustomization.yaml").string());
  static const std::set<std::string> known{"apiVersion", "kind", "resources", "labels", "patches"};
  for (const auto& field : k)
    if (!known.count(field.first.as<std::string>()))
      throw std::runtime_error(dir.string() + ": kustomization field '" + field.first.as<std::string>() +
                               "' is not understood by this test's renderer: extend it");
  std::vector<YAML::Node> docs;
  for (const auto& r : k["resources"]) {
    const fs::path p = dir / r.as<std::string>();
    if (fs::is_directory(p)) {
      for (auto& d : render(p)) docs.push_back(d);
    } else {
      for (auto& d : YAML::LoadAllFromFile(p.string()))
        if (d.IsMap()) docs.push_back(d);
    }
  }
  for (const auto& set : k["labels"])
    for (auto& d : docs)
      for (const auto& pair : set["pairs"]) d["metadata"]["labels"][pair.first.as<std::string>()] = pair.second.as<std::string>();
  for (const auto& patch : k["patches"]) {
    const std::string target = patch["target"]["kind"].as<std::string>() + "/" + patch["target"]["name"].as<std::string>();
    int hits = 0;
    for (auto& d : docs)
      if (id_of(d) == target) {
        apply_json6902(d, YAML::LoadFile((dir / patch["path"].as<std::string>()).string()), patch["path"].as<std::string>());
        ++hits;
      }
    if (hits != 1) throw std::runtime_error(dir.string() + ": patch target " + target + " matched " + std::to_string(hits));
  }
  return docs;
}

std::map<std::string, YAML::Node> by_id(const std::vector<YAML::Node>& docs) {
  std::map<std::string, YAML::Node> out;
  for (const auto& d : docs) out[id_of(d)] = d;
  return out;
}

std::vector<std::string> strings(const YAML::Node& seq) {
  std::vector<std::string> out;
  for (const auto& s : seq) out.push_back(s.as<std::string>());
  return out;
}

// The value after `flag` ("--flag v" or "--flag=v"); "" when absent.
std::string flag_value(const std::vector<std::string>& args, const std::string& flag) {
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == flag && i + 1 < args.size()) return args[i + 1];
    if (args[i].rfind(flag + "=", 0) == 0) return args[i].substr(flag.size() + 1);
  }
  return "";
}

YAML::Node container(const YAML::Node& workload) { return workload["spec"]["template"]["spec"]["containers"][0]; }

// The mountPath of volume `name` in the container, and the volume itself.
std::string mount_of(const YAML::Node& workload, const std::string& volume) {
  for (const auto& m : container(workload)["volumeMounts"])
    if (m["name"].as<std::string>() == volume) return m["mountPath"].as<std::string>();
  return "";
}
YAML::Node volume(const YAML::Node& workload, const std::string& name) {
  for (const auto& v : workload["spec"]["template"]["spec"]["volumes"])
    if (v["name"].as<std::string>() == name) return v;
  return {};
}

// The volume whose mount holds `path` (its parent folder or the path itself).
std::string volume_holding(const YAML::Node& workload, const std::string& path) {
  for (const auto& m : container(workload)["volumeMounts"]) {
    const std::string at = m["mountPath"].as<std::string>();
    if (path == at || path.rfind(at + "/", 0) == 0) return m["name"].as<std::string>();
  }
  return "";
}

// --- what the image and the other deploy files say ---

struct Image {
  std::string binary;  // where the Dockerfile installs mapfw
  std::string workdir;
  std::string uid;
  std::set<std::string> exposed;
};

Image dockerfile() {
  const std::string text = slurp(kSource / "deploy/Dockerfile");
  Image image;
  std::smatch m;
  // The runtime stage copies the binary the build stage made.
  if (std::regex_search(text, m, std::regex(R"(COPY --from=build \S+ (\S+))"))) image.binary = m[1];
  if (std::regex_search(text, m, std::regex(R"(useradd[^\n]*--uid ([0-9]+))"))) image.uid = m[1];
  const std::regex workdir(R"(\nWORKDIR (\S+))");
  for (std::sregex_iterator it(text.begin(), text.end(), workdir), end; it != end; ++it)
    image.workdir = (*it)[1];  // the last one is the runtime's
  if (std::regex_search(text, m, std::regex(R"(\nEXPOSE ([0-9 ]+))"))) {
    std::istringstream ports(m[1].str());
    for (std::string p; ports >> p;) image.exposed.insert(p);
  }
  // The entrypoint (deploy/entrypoint.sh, copied in) runs that binary with the arguments.
  if (std::regex_search(text, m, std::regex(R"re(ENTRYPOINT \["([^"]+)"\])re"))) {
    std::smatch copy;
    EXPECT_TRUE(std::regex_search(text, copy, std::regex("COPY deploy/entrypoint.sh " + m[1].str())));
    EXPECT_NE(slurp(kSource / "deploy/entrypoint.sh").find("exec " + image.binary + " \"$@\""), std::string::npos);
  }
  return image;
}

class K8s : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = by_id(render(kSource / "deploy/k8s/base"));
    tls_ = by_id(render(kSource / "deploy/k8s/tls"));
    image_ = dockerfile();
    ASSERT_FALSE(image_.binary.empty());
    ASSERT_FALSE(image_.uid.empty());
  }
  std::map<std::string, YAML::Node> base_, tls_;
  Image image_;
};

TEST_F(K8s, BaseHasEveryPieceOfAClusterDeployment) {
  for (const char* id : {"StatefulSet/mapfw-coordinator", "Service/mapfw-coordinator", "Service/mapfw-coordinator-pods",
                         "Deployment/mapfw-worker", "HorizontalPodAutoscaler/mapfw-worker",
                         "PodDisruptionBudget/mapfw-worker"})
    EXPECT_TRUE(base_.count(id)) << id;
  EXPECT_EQ(base_.size(), 6u);
  EXPECT_EQ(tls_.size(), base_.size()) << "the TLS overlay adds nothing but patches";
}

TEST_F(K8s, ImageUserAndBinaryAreTheDockerfilesAndTheComposeFiles) {
  const YAML::Node compose = YAML::LoadFile((kSource / "docker-compose.yml").string());
  // Compose reads the image from $MAPFW_IMAGE, default after ':-' (the deployment check sets it).
  const std::string compose_image = compose["services"]["coordinator"]["image"].as<std::string>();
  EXPECT_EQ(compose["services"]["worker"]["image"].as<std::string>(), compose_image);
  std::smatch m;
  ASSERT_TRUE(std::regex_match(compose_image, m, std::regex(R"(\$\{MAPFW_IMAGE:-(.+)\})"))) << compose_image;
  const std::string image = m[1];
  for (const auto* set : {&base_, &tls_})
    for (const char* id : {"StatefulSet/mapfw-coordinator", "Deployment/mapfw-worker"}) {
      const YAML::Node w = set->at(id);
      EXPECT_EQ(container(w)["image"].as<std::string>(), image) << id;
      // args, not command: the image's ENTRYPOINT (the mapfw binary) stays.
      EXPECT_FALSE(container(w)["command"]) << id;
      const YAML::Node sc = w["spec"]["template"]["spec"]["securityContext"];
      EXPECT_EQ(sc["runAsUser"].as<std::string>(), image_.uid) << id;
      EXPECT_EQ(sc["fsGroup"].as<std::string>(), image_.uid) << id << ": the volumes must be the mapfw user's";
      EXPECT_TRUE(sc["runAsNonRoot"].as<bool>()) << id;
    }
  // Every probe runs the image's binary and its health subcommand.
  const YAML::Node c = container(base_.at("StatefulSet/mapfw-coordinator"));
  for (const char* probe : {"startupProbe", "readinessProbe", "livenessProbe"}) {
    const auto cmd = strings(c[probe]["exec"]["command"]);
    ASSERT_GE(cmd.size(), 2u) << probe;
    EXPECT_EQ(cmd[0], image_.binary) << probe;
    EXPECT_EQ(cmd[1], "health") << probe;
    EXPECT_EQ(flag_value(cmd, "--coordinator"), "127.0.0.1:" + flag_value(strings(c["args"]), "--port")) << probe;
  }
}

TEST_F(K8s, PortsServicesAndScrapeAnnotationsAgreeWithTheFlags) {
  const YAML::Node sts = base_.at("StatefulSet/mapfw-coordinator");
  const auto args = strings(container(sts)["args"]);
  EXPECT_EQ(args[0], "serve");
  EXPECT_EQ(flag_value(args, "--bind"), "0.0.0.0") << "a pod must listen beyond its loopback";
  const std::string grpc = flag_value(args, "--port"), metrics = flag_value(args, "--metrics-port");
  std::map<std::string, std::string> ports;  // name -> containerPort
  for (const auto& p : container(sts)["ports"]) ports[p["name"].as<std::string>()] = p["containerPort"].as<std::string>();
  EXPECT_EQ(ports["grpc"], grpc);
  EXPECT_EQ(ports["metrics"], metrics);
  EXPECT_EQ(image_.exposed, (std::set<std::string>{grpc, metrics})) << "the Dockerfile's EXPOSE";
  const YAML::Node annotations = sts["spec"]["template"]["metadata"]["annotations"];
  EXPECT_EQ(annotations["prometheus.io/scrape"].as<std::string>(), "true");
  EXPECT_EQ(annotations["prometheus.io/port"].as<std::string>(), metrics);
  EXPECT_EQ(annotations["prometheus.io/path"].as<std::string>(), "/metrics");

  // The Services select the coordinator's pods and reach its named ports.
  const YAML::Node pod_labels = sts["spec"]["template"]["metadata"]["labels"];
  for (const char* id : {"Service/mapfw-coordinator", "Service/mapfw-coordinator-pods"}) {
    const YAML::Node svc = base_.at(id);
    for (const auto& s : svc["spec"]["selector"])
      EXPECT_EQ(pod_labels[s.first.as<std::string>()].as<std::string>(), s.second.as<std::string>()) << id;
    for (const auto& p : svc["spec"]["ports"]) {
      const std::string target = p["targetPort"].as<std::string>();
      ASSERT_TRUE(ports.count(target)) << id << " targets a port the pod does not name: " << target;
      EXPECT_EQ(p["port"].as<std::string>(), ports[target]) << id;
    }
  }
  EXPECT_EQ(sts["spec"]["serviceName"].as<std::string>(), "mapfw-coordinator-pods");
  EXPECT_EQ(base_.at("Service/mapfw-coordinator-pods")["spec"]["clusterIP"].as<std::string>(), "None");

  // Workers dial the Service on its gRPC port.
  const auto worker = strings(container(base_.at("Deployment/mapfw-worker"))["args"]);
  EXPECT_EQ(worker[0], "work");
  EXPECT_EQ(flag_value(worker, "--coordinator"), "mapfw-coordinator:" + grpc);
}

TEST_F(K8s, PathsLieOnTheirVolumesAndSecretsAreTheDocumentedOnes) {
  const std::string docs = slurp(kSource / "docs/deploy.md");
  const YAML::Node sts = base_.at("StatefulSet/mapfw-coordinator");
  const auto args = strings(container(sts)["args"]);
  // The database (and its .files/ folder of shard files beside it) on the persistent volume.
  const std::string db = flag_value(args, "--db");
  const std::string data = volume_holding(sts, db);
  ASSERT_FALSE(data.empty()) << db << " is on no volume: it would die with the pod";
  EXPECT_EQ(sts["spec"]["volumeClaimTemplates"][0]["metadata"]["name"].as<std::string>(), data);
  EXPECT_EQ(mount_of(sts, data), image_.workdir) << "the Dockerfile's WORKDIR is the data folder";
  EXPECT_NE(docs.find(db), std::string::npos) << "docs/deploy.md should name the file to back up";

  for (const auto* set : {&base_, &tls_})
    for (const char* id : {"StatefulSet/mapfw-coordinator", "Deployment/mapfw-worker"}) {
      const YAML::Node w = set->at(id);
      const auto a = strings(container(w)["args"]);
      for (const auto& arg : a) EXPECT_NE(arg, "--token") << "token on a command line";
      const std::string token = flag_value(a, "--token-file");
      const std::string vol = volume_holding(w, token);
      ASSERT_FALSE(vol.empty()) << id << ": " << token;
      const YAML::Node secret = volume(w, vol)["secret"];
      EXPECT_EQ(secret["secretName"].as<std::string>(), "mapfw-token") << id;
      EXPECT_EQ(secret["defaultMode"].as<int>() & 07, 0) << id << ": the token must not be readable by others";
      EXPECT_EQ(fs::path(token).filename().string(), "token");
    }
  EXPECT_NE(docs.find("kubectl create secret generic mapfw-token --from-file=token="), std::string::npos);

  // TLS: the coordinator's cert and key, the workers' and probes' CA, all from mapfw-tls.
  const YAML::Node tsts = tls_.at("StatefulSet/mapfw-coordinator");
  const auto targs = strings(container(tsts)["args"]);
  std::vector<std::string> tls_paths{flag_value(targs, "--tls-cert"), flag_value(targs, "--tls-key")};
  for (const char* probe : {"startupProbe", "readinessProbe", "livenessProbe"})
    tls_paths.push_back(flag_value(strings(container(tsts)[probe]["exec"]["command"]), "--tls-ca"));
  for (const auto& p : tls_paths) {
    ASSERT_FALSE(p.empty());
    const std::string vol = volume_holding(tsts, p);
    ASSERT_FALSE(vol.empty()) << p;
    EXPECT_EQ(volume(tsts, vol)["secret"]["secretName"].as<std::string>(), "mapfw-tls") << p;
  }
  const YAML::Node tworker = tls_.at("Deployment/mapfw-worker");
  const std::string ca = flag_value(strings(container(tworker)["args"]), "--tls-ca");
  const YAML::Node wsecret = volume(tworker, volume_holding(tworker, ca))["secret"];
  EXPECT_EQ(wsecret["secretName"].as<std::string>(), "mapfw-tls");
  ASSERT_EQ(wsecret["items"].size(), 1u) << "workers get the CA only, never the private key";
  EXPECT_EQ(wsecret["items"][0]["key"].as<std::string>(), fs::path(ca).filename().string());
  EXPECT_NE(docs.find("kubectl create secret generic mapfw-tls --from-file=tls.crt="), std::string::npos);
  for (const auto& key : {"tls.crt=", "tls.key=", "ca.crt="}) EXPECT_NE(docs.find(std::string("--from-file=") + key), std::string::npos) << key;
}

TEST_F(K8s, ScalingDisruptionAndDrainFitTogether) {
  const YAML::Node deploy = base_.at("Deployment/mapfw-worker");
  const YAML::Node hpa = base_.at("HorizontalPodAutoscaler/mapfw-worker");
  EXPECT_EQ(hpa["spec"]["scaleTargetRef"]["kind"].as<std::string>(), "Deployment");
  EXPECT_EQ(hpa["spec"]["scaleTargetRef"]["name"].as<std::string>(), "mapfw-worker");
  EXPECT_EQ(hpa["spec"]["metrics"][0]["resource"]["name"].as<std::string>(), "cpu");
  EXPECT_TRUE(container(deploy)["resources"]["requests"]["cpu"]) << "CPU utilisation needs a CPU request";
  EXPECT_LE(hpa["spec"]["minReplicas"].as<int>(), hpa["spec"]["maxReplicas"].as<int>());
  const YAML::Node labels = deploy["spec"]["template"]["metadata"]["labels"];
  for (const char* id : {"PodDisruptionBudget/mapfw-worker"})
    for (const auto& s : base_.at(id)["spec"]["selector"]["matchLabels"])
      EXPECT_EQ(labels[s.first.as<std::string>()].as<std::string>(), s.second.as<std::string>()) << id;
  for (const auto& s : deploy["spec"]["selector"]["matchLabels"])
    EXPECT_EQ(labels[s.first.as<std::string>()].as<std::string>(), s.second.as<std::string>());
  // The coordinator's drain ends well before Kubernetes' SIGKILL.
  const YAML::Node sts = base_.at("StatefulSet/mapfw-coordinator");
  const int drain_ms = std::stoi(flag_value(strings(container(sts)["args"]), "--drain-ms"));
  EXPECT_GT(drain_ms, 0);
  EXPECT_LT(drain_ms + 5000, sts["spec"]["template"]["spec"]["terminationGracePeriodSeconds"].as<int>() * 1000);
  EXPECT_EQ(sts["spec"]["replicas"].as<int>(), 1) << "one coordinator per SQLite file";
}

// The same rendering as a real kustomize, where the machine has one.
TEST_F(K8s, RendersLikeKubectlKustomize) {
  if (mapfw::test::run_shell("command -v kubectl").code != 0) GTEST_SKIP() << "no kubectl here: the renderer above is the check";
  for (const auto& [dir, mine] : {std::pair{"base", &base_}, std::pair{"tls", &tls_}}) {
    const auto r = mapfw::test::stdout_of("kubectl kustomize " + (kSource / "deploy/k8s" / dir).string() + " 2>/dev/null");
    ASSERT_EQ(r.code, 0) << dir;
    std::vector<YAML::Node> docs;
    for (auto& d : YAML::LoadAll(r.out))
      if (d.IsMap()) docs.push_back(d);
    const auto theirs = by_id(docs);
    ASSERT_EQ(theirs.size(), mine->size()) << dir;
    for (const auto& [id, doc] : theirs) {
      ASSERT_TRUE(mine->count(id)) << dir << ": " << id;
      // Same document, keys in any order: compare canonical dumps of both sides' JSON-like form.
      auto canonical = [](const YAML::Node& n) {
        std::function<std::string(const YAML::Node&)> f = [&](const YAML::Node& x) -> std::string {
          if (x.IsMap()) {
            std::map<std::string, std::string> kv;
            for (const auto& e : x) kv[e.first.as<std::string>()] = f(e.second);
            std::string s = "{";
            for (const auto& [k, v] : kv) s += k + ":" + v + ",";
            return s + "}";
          }
          if (x.IsSequence()) {
            std::string s = "[";
            for (const auto& e : x) s += f(e) + ",";
            return s + "]";
          }
          return x.IsNull() ? "~" : x.as<std::string>();
        };
        return f(n);
      };
      EXPECT_EQ(canonical(doc), canonical(mine->at(id))) << dir << ": " << id;
    }
  }
}

// --- the containers' command lines, run ---

// Maps a container's paths and ports onto this machine: /data and the secret
// folders to scratch folders, 0.0.0.0 to loopback, fixed ports to free ones.
std::vector<std::string> localise(std::vector<std::string> args, const std::map<std::string, std::string>& folders,
                                  const std::map<std::string, std::string>& values) {
  for (auto& a : args) {
    for (const auto& [from, to] : values)
      if (a == from) a = to;
    for (const auto& [from, to] : folders) {
      if (a.rfind(from + "/", 0) == 0) a = to + a.substr(from.size());
      const auto eq = a.find('=');
      if (eq != std::string::npos && a.compare(eq + 1, from.size() + 1, from + "/") == 0) a = a.substr(0, eq + 1) + to + a.substr(eq + 1 + from.size());
    }
  }
  return args;
}

void run_containers(const std::map<std::string, YAML::Node>& rendered, const std::string& name, bool tls,
                    const std::string& image_binary) {
  unsetenv("MAPFW_TOKEN");
  const auto dir = mapfw::test::scratch_dir("k8s-" + name);
  fs::create_directories(dir / "data");
  fs::create_directories(dir / "secret");
  fs::create_directories(dir / "tls");
  std::ofstream(dir / "secret" / "token") << "k8s-test-token\n";
  fs::permissions(dir / "secret" / "token", fs::perms::owner_read | fs::perms::owner_write);
  std::ofstream(dir / "secret" / "metrics-token") << "k8s-test-metrics-token\n";
  fs::permissions(dir / "secret" / "metrics-token", fs::perms::owner_read | fs::perms::owner_write);
  if (tls) {
    // As docs/deploy.md makes them: a CA, and the coordinator's certificate signed by it for
    // the Service's name and the probes' loopback address.
    const std::string cmd = "cd " + (dir / "tls").string() +
                            " && openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=mapfw-ca"
                            " -keyout ca.key -out ca.crt 2>/dev/null"
                            " && openssl req -newkey rsa:2048 -nodes -subj /CN=mapfw-coordinator"
                            " -keyout tls.key -out tls.csr 2>/dev/null"
                            " && printf 'subjectAltName=DNS:mapfw-coordinator,IP:127.0.0.1' > san.ext"
                            " && openssl x509 -req -in tls.csr -CA ca.crt -CAkey ca.key -CAcreateserial -days 1"
                            " -extfile san.ext -out tls.crt 2>/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << "openssl could not make a certificate";
  }
  const YAML::Node sts = rendered.at("StatefulSet/mapfw-coordinator");
  const std::map<std::string, std::string> folders{{mount_of(sts, "data"), (dir / "data").string()},
                                                   {"/run/secrets/mapfw", (dir / "secret").string()},
                                                   {"/run/secrets/mapfw-tls", (dir / "tls").string()}};
  auto serve_args = localise(strings(container(sts)["args"]), folders,
                             {{"0.0.0.0", "127.0.0.1"}, {"50051", "0"}, {"9464", "0"}});
  serve_args.insert(serve_args.begin(), mapfw::test::mapfw_binary());
  mapfw::test::Process serve(serve_args, (dir / "serve.log").string());
  const auto port = serve.wait_for("listening on 127\\.0\\.0\\.1:([0-9]+)");
  ASSERT_TRUE(port) << serve.output();
  const auto metrics = serve.wait_for("metrics on http://127\\.0\\.0\\.1:([0-9]+)");
  ASSERT_TRUE(metrics) << serve.output();
  EXPECT_EQ(tls, serve.output().find(", TLS") != std::string::npos) << serve.output();
  EXPECT_TRUE(fs::exists(dir / "data" / "mapfw.sqlite"));

  for (const char* probe : {"startupProbe", "readinessProbe", "livenessProbe"}) {
    auto cmd = localise(strings(container(sts)[probe]["exec"]["command"]), folders, {{"127.0.0.1:50051", "127.0.0.1:" + *port}});
    ASSERT_EQ(cmd[0], image_binary);
    cmd[0] = mapfw::test::mapfw_binary();
    const auto [rc, out] = mapfw::test::run_command(cmd, dir / (std::string(probe) + ".log"));
    EXPECT_EQ(rc, 0) << name << " " << probe << ": " << out;
  }

  const YAML::Node deploy = rendered.at("Deployment/mapfw-worker");
  auto work_args = localise(strings(container(deploy)["args"]), folders,
                            {{"mapfw-coordinator:50051", "127.0.0.1:" + *port}, {"/cache", (dir / "cache").string()}});
  work_args.insert(work_args.begin(), mapfw::test::mapfw_binary());
  mapfw::test::Process worker(work_args, (dir / "worker.log").string());
  EXPECT_TRUE(worker.wait_for("registered as worker ([0-9]+)")) << worker.output() << serve.output();
  worker.signal(SIGTERM);
  EXPECT_EQ(worker.wait(), 0) << worker.output();
  serve.signal(SIGTERM);
  EXPECT_EQ(serve.wait(30000), 0) << serve.output();
}

TEST_F(K8s, CoordinatorProbesAndWorkerCommandLinesRun) { run_containers(base_, "base", false, image_.binary); }
TEST_F(K8s, TlsOverlayCommandLinesRun) { run_containers(tls_, "tls", true, image_.binary); }

}  // namespace
