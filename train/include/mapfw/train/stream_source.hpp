#pragma once
// Training rows generated online by LaCAM* on fresh instances
// (mapfw::tokens::RowStream, multi-threaded). The stream is a pure function of its
// seed, so a restart at row n reseeds it from (seed, n): a resumed run is
// reproducible, though it sees other instances than the uninterrupted run would.
#include <memory>
#include <string>

#include "mapfw/tokens/expert_data.hpp"
#include "mapfw/train/rows.hpp"

namespace mapfw::train {

class StreamRowSource : public RowSource {
 public:
  StreamRowSource(tokens::StreamOptions options, std::string name = "online expert stream");
  void next(std::span<Row> out) override;
  void restart_at(uint64_t rows_consumed) override;
  std::string describe() const override;

 private:
  void start(uint64_t seed);
  tokens::StreamOptions options_;
  std::string name_;
  uint64_t base_seed_;
  std::unique_ptr<tokens::RowStream> stream_;
  tokens::ShardRows buffer_;
};

}  // namespace mapfw::train
