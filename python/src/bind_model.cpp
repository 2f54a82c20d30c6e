// The MAPF-World model (model, interop): the engine's fast and world passes over token
// arrays, the Fast / Slow / Thinking policies acting in an Env, checkpoint import/export.
#include <pybind11/stl.h>

#include <vector>

#include "common.hpp"
#include "env.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/interop/checkpoint.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/model/policies.hpp"
#include "mapfw/model/weights.hpp"
#include "mapfw/tokens/sre.hpp"
#include "mapfw/tokens/vocab.hpp"

namespace mapfw::python {
namespace {

namespace tk = tokens;

// The CLI's --precision values (app/commands/precision_option.hpp); where the CPU lacks the
// instructions the engine runs fp32, which Model.precision shows.
model::Precision precision_of(const std::string& name) {
  try {
    return model::parse_precision(name);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("precision: ") + e.what());
  }
}

std::string solver_name(const std::string& mode, bool sample, bool shield) {
  return mode + (sample ? "+sample" : "") + (shield ? "+shield" : "");
}

class Model {
 public:
  Model(const std::string& path, int threads, const std::string& precision) {
    model::EngineOptions o;
    o.threads = threads;
    o.precision = precision_of(precision);
    engine_ = model::load_engine(path, o);
    path_ = path;
  }

  py::array_t<float> fast(const py::handle& obs) {
    py::object hold;
    const auto [tokens, n] = tokens_view(obs, hold, "obs");
    std::vector<float> logits(n * model::kFastActionLogits);
    {
      py::gil_scoped_release release;
      engine_->fast({tokens, n * tk::kSeqLen}, logits);
    }
    return to_numpy(std::move(logits), {static_cast<py::ssize_t>(n), model::kFastActionLogits});
  }

  py::tuple hybrid(const py::handle& obs) {
    if (!engine_->has_world_head())
      throw py::value_error(path_ + ": the model has no world head (a fast-only model)");
    py::object hold;
    const auto [tokens, n] = tokens_view(obs, hold, "obs");
    const size_t vocab = static_cast<size_t>(engine_->config().vocab);
    std::vector<float> fast(n * model::kFastActionLogits), world(n * tk::kSeqLen * vocab);
    {
      py::gil_scoped_release release;
      std::vector<float> sre(n * tk::kSeqLen * tk::kSreDims);
      for (size_t i = 0; i < n; ++i)
        tk::sre_features({tokens + i * tk::kSeqLen, static_cast<size_t>(tk::kSeqLen)},
                         std::span(sre).subspan(i * tk::kSeqLen * tk::kSreDims, tk::kSeqLen * tk::kSreDims),
                         engine_->sre_convention());
      engine_->hybrid({tokens, n * tk::kSeqLen}, sre, fast, world);
    }
    return py::make_tuple(to_numpy(std::move(fast), {static_cast<py::ssize_t>(n), model::kFastActionLogits}),
                          to_numpy(std::move(world), {static_cast<py::ssize_t>(n), tk::kSeqLen, static_cast<py::ssize_t>(vocab)}));
  }

  std::unique_ptr<EnvPolicy> policy(const std::string& mode, bool sample, bool shield) const {
    auto p = model::make_model_batch_policy(solver_name(mode, sample, shield), engine_);
    std::string name = p->solver_name();
    return std::make_unique<EnvPolicy>(std::move(p), std::move(name));
  }

  // One policy per (env, mode, seed), kept while it continues that env's episode.
  py::array_t<uint8_t> act(const EnvPtr& env, const std::string& mode, bool sample, uint64_t seed, bool shield) {
    const std::string name = solver_name(mode, sample, shield);
    std::erase_if(attached_, [&](const Attached& a) { return a.env.expired() || (a.env.lock() == env && !a.policy->continues(env)); });
    for (Attached& a : attached_)
      if (a.env.lock() == env && a.name == name && a.seed == seed) return a.policy->act(env);
    auto p = policy(mode, sample, shield);
    p->reset(env, seed);
    auto actions = p->act(env);
    attached_.push_back({env, name, seed, std::move(p)});
    return actions;
  }

  const model::Engine& engine() const { return *engine_; }
  const std::string& path() const { return path_; }

 private:
  struct Attached {
    std::weak_ptr<Env> env;
    std::string name;
    uint64_t seed;
    std::unique_ptr<EnvPolicy> policy;
  };
  std::shared_ptr<model::Engine> engine_;
  std::string path_;
  std::vector<Attached> attached_;
};

// The model's name in results (docs/weights.md, "Model identity"): the SHA-256 of its canonical
// content, the same after export and import (eval::model_identity names it so).
std::string identity(const model::Weights& w) { return model::content_sha256(w); }

interop::CheckpointFormat format_of(const std::string& name) {
  try {
    return interop::parse_checkpoint_format(name);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("format: ") + e.what());
  }
}

py::dict import_checkpoint(const std::string& checkpoint, const std::string& out, const std::string& format,
                           const std::string& name, int backbone_heads) {
  interop::ImportOptions io;
  io.name = name;
  io.backbone_heads = backbone_heads;
  const auto f = format_of(format);
  std::vector<std::string> notes;
  std::string sha;
  {
    py::gil_scoped_release release;
    auto imported = interop::import_checkpoint(checkpoint, f, io);
    model::write_weights(out, imported.weights);
    sha = identity(model::read_weights(out));  // named by the bytes on disk, as `mapfw model import` does
    notes = std::move(imported.notes);
  }
  py::dict d;
  d["path"] = out;
  d["model"] = sha;
  d["notes"] = notes;
  return d;
}

std::vector<std::string> export_checkpoint(const std::string& weights, const std::string& out, const std::string& format) {
  const auto f = format_of(format);
  py::gil_scoped_release release;
  return interop::export_checkpoint(model::read_weights(weights), f, out);
}

}  // namespace

void bind_model(py::module_& m) {
  py::class_<Model>(m, "Model", "A MAPF-World weight file (.mfw) on the Eigen inference engine.")
      .def(py::init<const std::string&, int, const std::string&>(), py::arg("path"), py::arg("threads") = 0,
           py::arg("precision") = "fp32",
           "threads: engine threads (0: every hardware thread); precision: the matrix products in fp32 (the "
           "reference), bf16 or int8 (docs/model.md), fp32 where the CPU lacks the instructions.")
      .def_property_readonly("precision", [](const Model& self) { return model::precision_name(self.engine().precision()); },
                             "What the matrix products run in.")
      .def("fast", &Model::fast, py::arg("obs"),
           "Action logits of observations ((n, 256) or (256,) token ids): float32 (n, 5), the fast head.")
      .def("hybrid", &Model::hybrid, py::arg("obs"),
           "Fast and world pass: (action logits (n, 5), world logits (n, 256, vocab)), the predicted next observation.")
      .def("policy", &Model::policy, py::arg("mode") = "fast", py::arg("sample") = false, py::arg("shield") = false,
           "A mapfw.Policy for an Env: mode 'fast', 'slow2', 'think2', ... (docs/model.md).")
      .def("act", &Model::act, py::arg("env"), py::arg("mode") = "fast", py::arg("sample") = false, py::arg("seed") = 0,
           py::arg("shield") = false,
           "The actions of every agent of env at its current step. The policy's episode state is kept between calls "
           "for the same env, mode and seed as long as each step gets one act.")
      .def_property_readonly("path", &Model::path)
      .def_property_readonly("has_world_head", [](const Model& self) { return self.engine().has_world_head(); })
      .def_property_readonly("threads", [](const Model& self) { return self.engine().threads(); })
      .def_property_readonly("config", [](const Model& self) { return self.engine().config().describe(); })
      .def_property_readonly("parameters", [](const Model& self) { return self.engine().weights().parameter_count(); })
      .def_property_readonly("identity", [](const Model& self) { return identity(self.engine().weights()); },
                             "The model's name in results: the SHA-256 of its content (configuration and tensors).")
      .def_property_readonly("file_sha256", [](const Model& self) { return sha256_hex(self.engine().weights().file_bytes()); },
                             "The SHA-256 of the weight file (provenance: what the service stores and fetches it by).")
      .def_property_readonly("metadata", [](const Model& self) { return self.engine().weights().metadata; })
      .def("__repr__", [](const Model& self) { return "<mapfw.Model " + self.path() + ": " + self.engine().config().describe() + ">"; });

  m.def("import_checkpoint", &import_checkpoint, py::arg("checkpoint"), py::arg("out"), py::arg("format") = "mapf-gpt",
        py::arg("name") = "", py::arg("backbone_heads") = 0,
        "A PyTorch checkpoint (format 'mapf-gpt' or 'mapf-world') as a weight file at `out`, as `mapfw model import`. "
        "Returns {path, model (its identity), notes}.");
  m.def("export_checkpoint", &export_checkpoint, py::arg("weights"), py::arg("out"), py::arg("format") = "mapf-world",
        "A weight file as a PyTorch checkpoint ('mapf-gpt' or 'mapf-world'), as `mapfw model export`. Returns the notes.");
}

}  // namespace mapfw::python
