// Atomic file replacement: temporary file, fsync, rename, fsync of the directory.
#include "mapfw/core/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace mapfw {
namespace {

std::string reason(int err) { return std::generic_category().message(err); }

// A name no other writer (thread or process) uses at the same time; EEXIST is retried anyway.
std::filesystem::path temp_name(const std::filesystem::path& path, unsigned attempt) {
  static std::atomic<uint64_t> counter{0};
  const uint64_t n = counter.fetch_add(1, std::memory_order_relaxed);
  std::filesystem::path temp = path;
  temp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(n) + (attempt ? "." + std::to_string(attempt) : "");
  return temp;
}

}  // namespace

WriteError::WriteError(const std::string& path, const std::string& what, int err)
    : std::runtime_error(path + ": " + what + (err ? ": " + reason(err) : std::string())),
      path_(path),
      code_(err, std::generic_category()) {}

bool WriteError::is_disk_full() const {
  const int e = code_.value();
  return e == ENOSPC || e == EFBIG || e == EDQUOT;
}

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  for (unsigned attempt = 0; fd_ < 0; ++attempt) {
    temp_ = temp_name(path_, attempt);
    // O_EXCL: never open a file (or follow a link) that someone else put there.
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0 && (errno != EEXIST || attempt >= 100)) {
      const int err = errno;
      throw WriteError(path_.string(), "cannot create temporary file " + temp_.string(), err);
    }
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temp_.empty()) ::unlink(temp_.c_str());
  temp_.clear();
}

void AtomicFile::fail(const std::string& what, int err) {
  discard();
  throw WriteError(path_.string(), what, err);
}

namespace {
constexpr size_t kBufferBytes = size_t{1} << 16;  // small writes gathered before write(2)
}  // namespace

void AtomicFile::write(const void* data, size_t bytes) {
  if (fd_ < 0) throw WriteError(path_.string(), "write after commit or failure", 0);
  const auto* p = static_cast<const char*>(data);
  size_ += bytes;
  if (buffer_.size() + bytes < kBufferBytes) {
    buffer_.append(p, bytes);
    return;
  }
  flush();
  if (bytes >= kBufferBytes) write_through(p, bytes);
  else buffer_.append(p, bytes);
}

void AtomicFile::flush() {
  if (buffer_.empty()) return;
  write_through(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void AtomicFile::write_through(const char* p, size_t bytes) {
  while (bytes > 0) {
    const ssize_t n = ::write(fd_, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("cannot write " + std::to_string(bytes) + " bytes at offset " + std::to_string(on_disk_), n < 0 ? errno : ENOSPC);
    p += n, bytes -= static_cast<size_t>(n), on_disk_ += static_cast<uint64_t>(n);
  }
}

void AtomicFile::write_at(uint64_t offset, const void* data, size_t bytes) {
  if (fd_ < 0) throw WriteError(path_.string(), "write after commit or failure", 0);
  if (offset > size_ || bytes > size_ - offset)
    throw std::out_of_range(path_.string() + ": write_at beyond the bytes written so far");
  flush();
  const auto* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::pwrite(fd_, p, bytes, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("cannot rewrite " + std::to_string(bytes) + " bytes at offset " + std::to_string(offset), n < 0 ? errno : ENOSPC);
    p += n, bytes -= static_cast<size_t>(n), offset += static_cast<uint64_t>(n);
  }
}

void AtomicFile::commit() {
  if (committed_) return;
  if (fd_ < 0) throw WriteError(path_.string(), "commit after a failed write", 0);
  flush();
  // A failed fsync is not retried: the kernel may have dropped the dirty pages
  // already, so a second fsync could report success for lost data.
  if (::fsync(fd_) != 0) fail("cannot sync " + temp_.string(), errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("cannot close " + temp_.string(), errno);
  if (::rename(temp_.c_str(), path_.c_str()) != 0) fail("cannot rename " + temp_.string() + " into place", errno);
  temp_.clear();
  committed_ = true;
  sync_directory(path_.parent_path().empty() ? std::filesystem::path(".") : path_.parent_path());
}

void AtomicFile::commit_as(const std::filesystem::path& path) {
  if (path.parent_path() != path_.parent_path())
    throw WriteError(path.string(), "not in the directory of its temporary file " + temp_.string(), 0);
  path_ = path;
  commit();
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  AtomicFile file(path);
  file.write(bytes);
  file.commit();
}

void sync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw WriteError(dir.string(), "cannot open directory to sync it", errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && err != EINVAL) throw WriteError(dir.string(), "cannot sync directory", err);
}

}  // namespace mapfw
