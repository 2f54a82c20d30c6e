#pragma once
// The connections the store reads through. With `count` > 0 they are read-only connections of
// their own to the file, so in WAL mode a read (a job's status, a listing, results, a model, a
// metrics scrape) sees the last commit and never waits behind the writer's transaction (a
// million-shard job going in once made GetJob wait 1.3 s for a batch). With 0, every read goes
// through the writer's one connection behind its mutex, as the store did before (kept so that a
// benchmark can measure the difference in one run, and for a file that is not in WAL mode).
#include <condition_variable>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "mapfw/storage/sqlite.hpp"

namespace mapfw::storage {

class ReadConnections {
 public:
  ReadConnections(Database& writer, std::mutex& writer_mutex, int count);

  // One connection, the caller's alone until this ends.
  class Held {
   public:
    Held(Held&& other) noexcept
        : owner_(std::exchange(other.owner_, nullptr)), writer_lock_(std::move(other.writer_lock_)), db_(other.db_) {}
    Held& operator=(Held&&) = delete;
    ~Held();
    Database& db() const { return *db_; }

   private:
    friend class ReadConnections;
    Held(ReadConnections& owner, Database& db) : owner_(&owner), db_(&db) {}
    explicit Held(std::unique_lock<std::mutex> writer_lock, Database& writer)
        : writer_lock_(std::move(writer_lock)), db_(&writer) {}
    ReadConnections* owner_ = nullptr;  // the pool to give a read-only connection back to
    std::unique_lock<std::mutex> writer_lock_;
    Database* db_;
  };
  // Waits for a free connection (there are as many as configured; a read is a few index lookups).
  Held take();
  int count() const { return static_cast<int>(readers_.size()); }

 private:
  void give_back(Database& db);

  Database& writer_;
  std::mutex& writer_mutex_;
  std::vector<std::unique_ptr<Database>> readers_;
  std::mutex mutex_;
  std::condition_variable freed_;
  std::vector<Database*> free_;
};

}  // namespace mapfw::storage
