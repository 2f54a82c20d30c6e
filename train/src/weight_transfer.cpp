// Torch network <-> engine weight file, by tensor name (the model contract).
#include "mapfw/train/weight_transfer.hpp"

#include <cstring>
#include <set>

#include "mapfw/core/errors.hpp"
#include "mapfw/model/tensor_table.hpp"

namespace mapfw::train {

model::Weights to_weights(MapfWorldNet& net, const std::string& metadata) {
  torch::NoGradGuard no_grad;
  model::Weights weights(net->config());
  std::set<std::string> written;
  for (const auto& item : net->named_parameters()) {
    const auto& spec = weights.spec(item.key());  // throws on a name outside the contract
    auto cpu = item.value().detach().to(torch::kCPU, torch::kFloat32).contiguous();
    if (std::vector<int64_t>(cpu.sizes().begin(), cpu.sizes().end()) != spec.shape) {
      throw std::logic_error("tensor " + item.key() + " has shape " + model::shape_text(cpu.sizes().vec()) +
                             ", the weight file expects " + model::shape_text(spec.shape));
    }
    auto out = weights.tensor(item.key());
    std::memcpy(out.data(), cpu.data_ptr<float>(), out.size() * sizeof(float));
    written.insert(item.key());
  }
  for (const auto& spec : weights.specs()) {
    if (!written.count(spec.name)) throw std::logic_error("the network has no tensor " + spec.name);
  }
  weights.metadata = metadata;
  return weights;
}

void load_weights(MapfWorldNet& net, const model::Weights& weights, const std::string& source) {
  if (!(weights.config() == net->config())) {
    throw InputError(source, 0,
                     "config: the weights are " + weights.config().describe() + ", the network is " +
                         net->config().describe());
  }
  torch::NoGradGuard no_grad;
  for (auto& item : net->named_parameters()) {
    if (!weights.has(item.key())) throw InputError(source, 0, "tensor " + item.key() + " is missing");
    auto data = weights.tensor(item.key());
    auto& target = item.value();
    if (static_cast<int64_t>(data.size()) != target.numel()) {
      throw InputError(source, 0, "tensor " + item.key() + " has " + std::to_string(data.size()) + " values, expected " +
                                      std::to_string(target.numel()));
    }
    auto cpu = torch::from_blob(const_cast<float*>(data.data()), target.sizes(), torch::kFloat32);
    target.copy_(cpu.to(target.device(), target.scalar_type()));
  }
}

}  // namespace mapfw::train
