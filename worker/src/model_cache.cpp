#include "mapfw/worker/model_cache.hpp"

#include <filesystem>
#include <stdexcept>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/proto/job_spec.hpp"
#include "mapfw/proto/security.hpp"

namespace mapfw::worker {

std::string ModelCache::path(const std::string& sha256) {
  namespace fs = std::filesystem;
  if (!proto::is_model_hash(sha256)) throw std::runtime_error("model hash '" + sha256.substr(0, 80) + "' is not 64 hex digits");
  std::lock_guard lock(mutex_);
  const auto path = fs::path(options_.cache_dir) / "models" / sha256;
  // Only a plain file counts: a link planted in a shared cache folder is replaced, not followed.
  if (fs::is_symlink(path) || (fs::exists(path) && !fs::is_regular_file(path))) {
    log("cached model " + path.string() + " is not a plain file; fetching it again");
    fs::remove_all(path);
  }
  if (fs::exists(path)) {
    if (verified_.count(sha256)) return path.string();
    const std::string on_disk = sha256_file(path.string()).sha256_hex;
    if (on_disk == sha256) {
      verified_.insert(sha256);
      return path.string();
    }
    log("cached model " + path.string() + " has hash " + on_disk.substr(0, 12) + ", not its name; fetching it again");
    fs::remove(path);
  }
  fs::create_directories(path.parent_path());
  fetch(sha256, path.string());
  verified_.insert(sha256);
  log("fetched model " + sha256.substr(0, 12));
  return path.string();
}

void ModelCache::fetch(const std::string& sha256, const std::string& path) {
  v1::FetchModelRequest request;
  request.set_sha256(sha256);
  grpc::ClientContext context;
  proto::prepare_call(context, options_.token, std::chrono::minutes(10));
  auto reader = stub_.FetchModel(&context, request);
  Sha256 hash;
  // A temporary file of its own (created exclusively) per fetch: workers on one machine share
  // the cache, and two fetching the same model must not write into each other's file. It is
  // renamed into place only once the hash matches, and removed on any failure.
  AtomicFile out(path);
  v1::ModelChunk chunk;
  int64_t size = 0;
  while (reader->Read(&chunk)) {
    size += static_cast<int64_t>(chunk.data().size());
    if (size > options_.max_model_bytes) {
      context.TryCancel();
      throw std::runtime_error("model " + sha256.substr(0, 12) + " is larger than the " +
                               std::to_string(options_.max_model_bytes) + " bytes this worker fetches (--max-model-bytes)");
    }
    out.write(chunk.data().data(), chunk.data().size());
    hash.update(chunk.data());
  }
  const auto status = reader->Finish();
  if (!status.ok()) throw std::runtime_error("fetching model " + sha256 + ": " + status.error_message());
  const std::string got = hash.hex();
  if (got != sha256) throw std::runtime_error("model " + sha256 + " arrived with hash " + got);
  out.commit();
}

}  // namespace mapfw::worker
