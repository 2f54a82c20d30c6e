#include "read_connections.hpp"

namespace mapfw::storage {

ReadConnections::ReadConnections(Database& writer, std::mutex& writer_mutex, int count)
    : writer_(writer), writer_mutex_(writer_mutex) {
  for (int i = 0; i < count; ++i) {
    readers_.push_back(std::make_unique<Database>(writer.path(), Database::Access::ReadOnly));
    free_.push_back(readers_.back().get());
  }
}

ReadConnections::Held ReadConnections::take() {
  if (readers_.empty()) return Held(std::unique_lock(writer_mutex_), writer_);
  std::unique_lock lock(mutex_);
  freed_.wait(lock, [&] { return !free_.empty(); });
  Database* db = free_.back();
  free_.pop_back();
  return Held(*this, *db);
}

void ReadConnections::give_back(Database& db) {
  {
    std::lock_guard lock(mutex_);
    free_.push_back(&db);
  }
  freed_.notify_one();
}

ReadConnections::Held::~Held() {
  if (owner_) owner_->give_back(*db_);
}

}  // namespace mapfw::storage
