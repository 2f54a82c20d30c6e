#include "reservations.hpp"

#include <algorithm>
#include <bit>

namespace mapfw::solvers::lns {

void Reservations::grow(int horizon) {
  if (horizon <= horizon_) return;
  const int target = (std::max(horizon, horizon_ + horizon_ / 4 + 8) + 63) & ~63;
  const int words = target / 64;
  std::vector<int32_t> wider(static_cast<size_t>(target) * cells_, -1);
  std::vector<uint64_t> wider_bits(static_cast<size_t>(words) * cells_ * kPlanes, 0);
  for (size_t v = 0; v < static_cast<size_t>(cells_); ++v) {
    std::copy_n(occ_.begin() + static_cast<std::ptrdiff_t>(v * horizon_), horizon_,
                wider.begin() + static_cast<std::ptrdiff_t>(v * target));
    for (size_t plane = 0; plane < kPlanes; ++plane) {
      std::copy_n(bits_.begin() + static_cast<std::ptrdiff_t>((v * kPlanes + plane) * words_), words_,
                  wider_bits.begin() + static_cast<std::ptrdiff_t>((v * kPlanes + plane) * words));
    }
  }
  occ_.swap(wider);
  bits_.swap(wider_bits);
  if (layered()) {
    // The new steps are past every reserved path's end: all those agents are parked.
    layers_.resize(static_cast<size_t>(target) * kPlanes * layer_words_, 0);
    for (int t = horizon_; t < target; ++t) {
      std::copy(parked_layer_.begin(), parked_layer_.end(),
                layers_.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(t) * kPlanes * layer_words_));
    }
  }
  horizon_ = target;
  words_ = words;
}

void Reservations::add(int agent, const Path& path) {
  grow(static_cast<int>(path.size()));
  for (size_t t = 0; t < path.size(); ++t) {
    const CellId v = path[t];
    const int ti = static_cast<int>(t);
    const uint64_t mask = uint64_t{1} << (t & 63);
    uint64_t& busy = word(ti, v, kBusy);
    visits_[v] += (busy & mask) == 0;
    busy |= mask;
    const bool moves = t + 1 < path.size() && path[t + 1] != v;
    const int plane = moves ? direction(v, path[t + 1]) : kBusy;
    if (moves) word(ti, v, plane) |= mask;
    occ_[static_cast<size_t>(v) * horizon_ + t] = agent;
    if (layered()) {
      set_layer_bit(ti, kBusy, v, true);
      if (moves) set_layer_bit(ti, plane, v, true);
    }
  }
  parked_since_[path.back()] = static_cast<int>(path.size()) - 1;
  parked_agent_[path.back()] = agent;
  if (layered()) {
    for (int t = static_cast<int>(path.size()); t < horizon_; ++t) set_layer_bit(t, kBusy, path.back(), true);
    parked_layer_[static_cast<size_t>(path.back() >> 6)] |= uint64_t{1} << (path.back() & 63);
  }
}

void Reservations::remove(int agent, const Path& path) {
  for (size_t t = 0; t < path.size(); ++t) {
    const CellId v = path[t];
    const int ti = static_cast<int>(t);
    const uint64_t mask = uint64_t{1} << (t & 63);
    int32_t& slot = occ_[static_cast<size_t>(v) * horizon_ + t];
    uint64_t& busy = word(ti, v, kBusy);
    if ((busy & mask) && slot == agent) {
      busy &= ~mask;
      for (int plane = 1; plane < kPlanes; ++plane) word(ti, v, plane) &= ~mask;
      slot = -1;
      --visits_[v];
      if (layered()) {
        set_layer_bit(ti, kBusy, v, false);
        if (t + 1 < path.size() && path[t + 1] != v) set_layer_bit(ti, direction(v, path[t + 1]), v, false);
      }
    }
  }
  if (parked_agent_[path.back()] == agent) {
    parked_since_[path.back()] = kNever;
    parked_agent_[path.back()] = -1;
    if (layered()) {
      for (int t = static_cast<int>(path.size()); t < horizon_; ++t) set_layer_bit(t, kBusy, path.back(), false);
      parked_layer_[static_cast<size_t>(path.back() >> 6)] &= ~(uint64_t{1} << (path.back() & 63));
    }
  }
}

int Reservations::free_forever_from(CellId v) const {
  if (parked_agent_[v] >= 0) return kNever;
  if (visits_[v] == 0) return 0;
  const uint64_t* row = bits_.data() + (static_cast<size_t>(v) * kPlanes + kBusy) * words_;
  for (int w = words_ - 1; w >= 0; --w) {
    const uint64_t busy = row[w];
    if (busy != 0) return w * 64 + (63 - std::countl_zero(busy)) + 1;
  }
  return 0;
}

bool Reservations::fits(const Path& path) const {
  if (agent_at(0, path[0]) >= 0) return false;
  for (size_t t = 0; t + 1 < path.size(); ++t) {
    if (!move_allowed(static_cast<int>(t), path[t], path[t + 1])) return false;
  }
  return free_forever_from(path.back()) <= static_cast<int>(path.size()) - 1;
}

void Reservations::safe_intervals(CellId v, std::vector<std::pair<int, int>>& out) const {
  const int parked = parked_agent_[v] >= 0 ? parked_since_[v] : kNever;
  int first = 0;
  if (visits_[v] > 0) {
    const uint64_t* row = bits_.data() + (static_cast<size_t>(v) * kPlanes + kBusy) * words_;
    for (int w = 0; w < words_; ++w) {
      for (uint64_t bits = row[w]; bits != 0; bits &= bits - 1) {
        const int t = w * 64 + std::countr_zero(bits);
        if (t >= parked) break;
        if (first < t) out.emplace_back(first, t - 1);
        first = t + 1;
      }
    }
  }
  if (parked == kNever) {
    out.emplace_back(first, kNever);
  } else if (first < parked) {
    out.emplace_back(first, parked - 1);
  }
}

}  // namespace mapfw::solvers::lns
