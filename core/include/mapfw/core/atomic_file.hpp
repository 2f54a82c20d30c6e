#pragma once
// Files that appear whole or not at all, for every writer in the project
// (weights, shards, exports, store files, checkpoints, the model cache).
//
// Bytes go to a new file in the same directory as the target, created
// exclusively (O_CREAT|O_EXCL: nothing planted under that name is followed or
// shared with another writer). commit() fsyncs the file, renames it over the
// target and fsyncs the directory, so after commit() returns the new content
// survives a crash or power cut, and before it the old content (or no file) is
// what a reader sees. Any failure, or destruction without commit(), removes the
// temporary file. Errors are WriteError, naming the path and the system's reason.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace mapfw {

// A file could not be written. code() is the errno behind it (ENOSPC, EFBIG,
// EDQUOT for a full disk or quota; see is_disk_full()).
class WriteError : public std::runtime_error {
 public:
  WriteError(const std::string& path, const std::string& what, int err);
  const std::string& path() const { return path_; }
  std::error_code code() const { return code_; }
  // The write failed for lack of space (disk, quota, or file size limit): retrying later may succeed.
  bool is_disk_full() const;

 private:
  std::string path_;
  std::error_code code_;
};

class AtomicFile {
 public:
  // Creates the temporary file beside `path` (its directory must exist).
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();  // without commit(): the temporary file is removed, `path` untouched
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Small writes are gathered in a 64 KiB buffer (a writer may emit a few bytes at a time).
  void write(const void* data, size_t bytes);
  void write(std::string_view bytes) { write(bytes.data(), bytes.size()); }
  // Overwrites bytes written earlier (a header whose counts are known only at the end).
  void write_at(uint64_t offset, const void* data, size_t bytes);
  uint64_t size() const { return size_; }  // bytes written so far: where the next write() goes

  const std::filesystem::path& path() const { return path_; }
  // For a library that writes by file name (it must write into this existing file, not replace it).
  const std::filesystem::path& temp_path() const { return temp_; }

  // fsync, rename over path(), fsync the directory. After a throw nothing is left behind.
  void commit();
  // The same, renamed over `path` instead: a name known only once the content is (a file named
  // by its hash). It must be in path()'s directory, where the temporary file is.
  void commit_as(const std::filesystem::path& path);
  bool committed() const { return committed_; }

 private:
  [[noreturn]] void fail(const std::string& what, int err);
  void discard() noexcept;
  void write_through(const char* data, size_t bytes);  // to the file, at the end
  void flush();

  std::filesystem::path path_, temp_;
  int fd_ = -1;
  uint64_t size_ = 0;     // bytes written, buffered ones included
  uint64_t on_disk_ = 0;  // bytes handed to the file
  std::string buffer_;
  bool committed_ = false;
};

// The whole content at once: the common case.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

// fsync a directory, so a rename or create inside it is durable. Filesystems that
// cannot sync a directory (EINVAL) are accepted, as SQLite does.
void sync_directory(const std::filesystem::path& dir);

}  // namespace mapfw
