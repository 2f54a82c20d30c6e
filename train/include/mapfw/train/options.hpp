#pragma once
// The trainer's command-line options, defined once: `mapfw train` (CLI11) and the
// stand-alone `mapfw-train` (no CLI library, for bare GPU machines) both read this table.
#include <functional>
#include <string>
#include <vector>

#include "mapfw/train/train_config.hpp"

namespace mapfw::train {

struct TrainOption {
  std::string name;  // without the leading "--"
  std::string help;
  bool flag = false;                              // takes no value
  std::function<void(const std::string&)> set;    // parses and stores; throws std::invalid_argument
  std::function<std::string()> current;           // the value now (shown as the default)
};

// Options bound to the fields of `config` (which must outlive the table).
std::vector<TrainOption> train_options(TrainConfig& config);

// "--name value", "--name=value" and "--flag"; throws std::invalid_argument naming the option.
void parse_train_args(const std::vector<std::string>& args, TrainConfig& config);

// Help text listing every option with its default.
std::string train_usage(const std::string& program);

// Checks ranges and combinations; throws std::invalid_argument naming the option.
void validate(const TrainConfig& config);

}  // namespace mapfw::train
