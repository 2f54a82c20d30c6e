#pragma once
// The text files of a training run's output folder (metrics.csv, train.log) cut back to a
// checkpoint's step before a resumed run appends to them. A trainer killed after its last
// checkpoint has logged steps the resumed run will do again, and one killed mid-write
// leaves a half line: both would otherwise stay in the files, the half line joined to the
// resumed run's first row.
#include <cstdint>
#include <filesystem>

namespace mapfw::train {

// metrics.csv: the header and the rows up to `step` (the first column); the first row past
// it, a row that does not start with a step number, and a last line without its newline end
// the kept part. Rewritten atomically, only where something is cut. Returns the lines cut.
int64_t trim_metrics_to_step(const std::filesystem::path& metrics_csv, int64_t step);

// train.log: the lines before the first "step N/..." or "eval step N ..." line with N > `step`;
// a last line without its newline goes too. Returns the lines cut.
int64_t trim_log_to_step(const std::filesystem::path& train_log, int64_t step);

}  // namespace mapfw::train
