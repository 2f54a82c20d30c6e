#include "mapfw/worker/lease_set.hpp"

namespace mapfw::worker {

std::string lease_key(const v1::ShardRef& r) {
  return std::to_string(r.job_id()) + "/" + std::to_string(r.shard_index()) + "/" + std::to_string(r.attempt());
}

LeaseSet::Lease::Lease(LeaseSet& set, const v1::ShardRef& ref) : set_(set), ref_(ref), key_(lease_key(ref)) {
  std::lock_guard lock(set_.mutex_);
  set_.held_[key_] = this;
  if (set_.aborting_) abort_ = true;  // taken while the worker stops: run nothing, give it back
}

LeaseSet::Lease::~Lease() {
  std::lock_guard lock(set_.mutex_);
  set_.held_.erase(key_);
}

std::vector<v1::ShardRef> LeaseSet::refs() const {
  std::lock_guard lock(mutex_);
  std::vector<v1::ShardRef> out;
  for (const auto& [key, lease] : held_) out.push_back(lease->ref_);
  return out;
}

void LeaseSet::mark_lost(const google::protobuf::RepeatedPtrField<v1::ShardRef>& refs) {
  std::lock_guard lock(mutex_);
  for (const auto& ref : refs) {
    const auto it = held_.find(lease_key(ref));
    if (it == held_.end()) continue;
    it->second->lost_ = true;
    it->second->abort_ = true;
  }
}

void LeaseSet::abort_all() {
  std::lock_guard lock(mutex_);
  aborting_ = true;
  for (auto& [key, lease] : held_) lease->abort_ = true;
}

}  // namespace mapfw::worker
