#pragma once
// The shared secret every RPC carries and the TLS set-up of channels and servers.
// A token is read from a file or an environment variable, never from the command
// line (it would show in `ps`). Content hashes (models, shard files) are SHA-256
// from mapfw/core/sha256.hpp, the project's one implementation.
#include <chrono>
#include <memory>
#include <string>
#include <string_view>

#include <string>
#include <string_view>

#include <grpcpp/grpcpp.h>

namespace mapfw::proto {

inline constexpr const char* kTokenEnv = "MAPFW_TOKEN";
inline constexpr const char* kAuthMetadata = "authorization";  // value: "Bearer <token>"

// The token from `token_file` if given, else from $MAPFW_TOKEN; surrounding
// whitespace is dropped. Throws std::runtime_error if neither gives one.
std::string load_token(const std::string& token_file);

// A warning when `token_file` can be read by other users (an others bit set, or a group bit
// for a group other than this process's own), as ssh does for a private key; "" when it
// cannot (or no file is given).
std::string token_file_warning(const std::string& token_file);

// Compares every byte whatever the first difference, so timing tells nothing.
bool same_secret(std::string_view got, std::string_view expected);

// Constant-time check of the request's bearer token.
bool token_matches(const grpc::ServerContext& context, const std::string& token);

// TLS: with cert+key the server speaks TLS; with a CA file a client verifies the server.
struct TlsFiles {
  std::string cert_file, key_file;  // server side
  std::string ca_file;              // client side (root certificate)
  bool server_enabled() const { return !cert_file.empty(); }
};
std::shared_ptr<grpc::ServerCredentials> server_credentials(const TlsFiles& tls);
std::shared_ptr<grpc::Channel> make_channel(const std::string& address, const TlsFiles& tls);

// Adds the token and a deadline to a client call.
void prepare_call(grpc::ClientContext& context, const std::string& token, std::chrono::milliseconds deadline);

std::string read_file_bytes(const std::string& path);

}  // namespace mapfw::proto
