#include "mapfw/proto/security.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mapfw::proto {
namespace {

std::string trim(std::string s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

}  // namespace

std::string read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

std::string load_token(const std::string& token_file) {
  std::string token;
  if (!token_file.empty()) {
    token = trim(read_file_bytes(token_file));
    if (token.empty()) throw std::runtime_error(token_file + ": the token file is empty");
    return token;
  }
  if (const char* env = std::getenv(kTokenEnv)) token = trim(env);
  if (token.empty())
    throw std::runtime_error(std::string("no token: give --token-file FILE or set $") + kTokenEnv);
  return token;
}

std::string token_file_warning(const std::string& token_file) {
  struct stat st {};
  if (token_file.empty() || ::stat(token_file.c_str(), &st) != 0) return "";
  // Group bits are fine when the group is this process's own: Kubernetes mounts a Secret
  // group-readable (mode 0440) for the pod's fsGroup, which is the process's group.
  const bool others = (st.st_mode & 007) != 0;
  const bool other_group = (st.st_mode & 070) != 0 && st.st_gid != ::getegid();
  if (!others && !other_group) return "";
  char mode[8];
  std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
  return "warning: " + token_file + " can be read by other users (mode " + mode + "); chmod 600 " + token_file;
}

bool same_secret(std::string_view got, std::string_view expected) {
  unsigned diff = got.size() != expected.size();
  for (size_t i = 0; i < expected.size(); ++i) diff |= static_cast<unsigned>(expected[i] ^ (i < got.size() ? got[i] : 0));
  return diff == 0;
}

bool token_matches(const grpc::ServerContext& context, const std::string& token) {
  const auto& meta = context.client_metadata();
  auto it = meta.find(kAuthMetadata);
  if (it == meta.end()) return false;
  return same_secret(std::string_view(it->second.data(), it->second.size()), "Bearer " + token);
}

std::shared_ptr<grpc::ServerCredentials> server_credentials(const TlsFiles& tls) {
  if (!tls.server_enabled()) return grpc::InsecureServerCredentials();
  if (tls.key_file.empty()) throw std::runtime_error("TLS: --tls-cert needs --tls-key");
  grpc::SslServerCredentialsOptions options;
  options.pem_key_cert_pairs.push_back({read_file_bytes(tls.key_file), read_file_bytes(tls.cert_file)});
  return grpc::SslServerCredentials(options);
}

std::shared_ptr<grpc::Channel> make_channel(const std::string& address, const TlsFiles& tls) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  // Reconnect quickly after a coordinator restart (gRPC's default backoff grows to 2 minutes).
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2000);
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 100);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 100);
  std::shared_ptr<grpc::ChannelCredentials> creds;
  if (tls.ca_file.empty()) {
    creds = grpc::InsecureChannelCredentials();
  } else {
    grpc::SslCredentialsOptions options;
    options.pem_root_certs = read_file_bytes(tls.ca_file);
    creds = grpc::SslCredentials(options);
  }
  return grpc::CreateCustomChannel(address, creds, args);
}

void prepare_call(grpc::ClientContext& context, const std::string& token, std::chrono::milliseconds deadline) {
  context.AddMetadata(kAuthMetadata, "Bearer " + token);
  context.set_deadline(std::chrono::system_clock::now() + deadline);
}

}  // namespace mapfw::proto
