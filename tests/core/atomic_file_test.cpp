// AtomicFile: content, replacement, and that no temporary file survives any failure.
#include "mapfw/core/atomic_file.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <optional>

#include "test_files.hpp"

namespace mapfw {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The WriteError that f throws; a test failure (and nothing) if it throws none.
std::optional<WriteError> write_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const WriteError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a WriteError";
  return std::nullopt;
}

TEST(AtomicFile, WritesAndReplacesWholeContent) {
  test::TempDir dir;
  const fs::path path = dir.file("a.bin");
  write_file_atomically(path, "first");
  EXPECT_EQ(test::read_file_bytes(path), "first");
  write_file_atomically(path, std::string(100000, 'x'));
  EXPECT_EQ(test::read_file_bytes(path), std::string(100000, 'x'));
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"a.bin"});
}

TEST(AtomicFile, WriteAtPatchesEarlierBytes) {
  test::TempDir dir;
  const fs::path path = dir.file("h.bin");
  AtomicFile f(path);
  f.write("0000body");
  EXPECT_EQ(f.size(), 8u);
  f.write_at(0, "HEAD", 4);
  EXPECT_THROW(f.write_at(6, "xyz", 3), std::out_of_range);  // beyond what was written
  EXPECT_FALSE(fs::exists(path));                             // nothing visible before commit()
  f.commit();
  EXPECT_EQ(test::read_file_bytes(path), "HEADbody");
}

TEST(AtomicFile, AbandonedWriteLeavesOldContentAndNoTemporary) {
  test::TempDir dir;
  const fs::path path = dir.file("keep.txt");
  write_file_atomically(path, "old");
  {
    AtomicFile f(path);
    f.write("new content never committed");
    EXPECT_TRUE(fs::exists(f.temp_path()));
    EXPECT_EQ(f.temp_path().parent_path(), path.parent_path());  // same directory: rename stays atomic
  }
  EXPECT_EQ(test::read_file_bytes(path), "old");
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"keep.txt"});
}

TEST(AtomicFile, MissingDirectoryIsAnErrorNamingThePath) {
  test::TempDir dir;
  const fs::path path = fs::path(dir.path()) / "no-such-dir" / "x.bin";
  const auto e = write_error_of([&] { write_file_atomically(path, "x"); });
  ASSERT_TRUE(e);
  EXPECT_NE(std::string(e->what()).find(path.string()), std::string::npos) << e->what();
  EXPECT_EQ(e->code().value(), ENOENT);
  EXPECT_FALSE(e->is_disk_full());
  EXPECT_TRUE(names_in(dir.path()).empty());
}

TEST(AtomicFile, FailedRenameLeavesNoTemporary) {
  test::TempDir dir;
  // A non-empty directory where the file should go: everything succeeds but the rename.
  const fs::path path = dir.file("occupied");
  fs::create_directories(path / "inside");
  AtomicFile f(path);
  f.write("data");
  const auto e = write_error_of([&] { f.commit(); });
  ASSERT_TRUE(e);
  EXPECT_NE(std::string(e->what()).find("rename"), std::string::npos) << e->what();
  EXPECT_NE(std::string(e->what()).find(path.string()), std::string::npos) << e->what();
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"occupied"});
  EXPECT_THROW(f.write("more"), WriteError);  // the failed file takes no more bytes
}

TEST(AtomicFile, ConcurrentWritersUseDistinctTemporaries) {
  test::TempDir dir;
  const fs::path path = dir.file("t.bin");
  // Two writers of the same target at once get distinct temporary files.
  AtomicFile a(path), b(path);
  EXPECT_NE(a.temp_path(), b.temp_path());
  a.write("aaaa");
  b.write("bb");
  b.commit();
  a.commit();
  EXPECT_EQ(test::read_file_bytes(path), "aaaa");
}

// A full disk, made real with a file size limit in a child process: the write
// fails with a clear, classified error, the old file is intact, and no
// temporary file is left.
TEST(AtomicFileFault, FileSizeLimitFailsCleanly) {
  test::TempDir dir;
  const fs::path path = dir.file("full.bin");
  write_file_atomically(path, "previous");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of being killed, as a full disk gives ENOSPC
    const rlimit limit{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    int code = 1;
    try {
      AtomicFile f(path);
      f.write(std::string(1000, 'a'));
      f.write(std::string(10000, 'b'));  // crosses the limit
      f.commit();
      code = 2;
    } catch (const WriteError& e) {
      const std::string what = e.what();
      code = e.is_disk_full() && what.find(path.string()) != std::string::npos ? 0 : 3;
    }
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "child died of signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0) << "2: the write did not fail, 3: the error did not name the path or was not disk-full";
  EXPECT_EQ(test::read_file_bytes(path), "previous");
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"full.bin"});
}

}  // namespace
}  // namespace mapfw
