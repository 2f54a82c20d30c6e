// The service (client, embedded): the thin client of the coordinator's protocol, and the
// embedded mode's coordinator and workers run from Python. Job specs are dicts in
// protobuf's JSON mapping of mapfw.v1.JobSpec (what `mapfw submit --spec` reads); statuses
// and result rows come back as dicts of Python values.
#include <google/protobuf/util/json_util.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <set>
#include <thread>

#include "common.hpp"
#include "interrupt.hpp"
#include "mapfw/client/client.hpp"
#include "mapfw/client/eval_job.hpp"
#include "mapfw/client/job_runner.hpp"
#include "mapfw/embedded/embedded.hpp"
#include "mapfw/proto/security.hpp"

namespace mapfw::python {
namespace {

namespace pb = google::protobuf;

// A message as a dict: every field by its proto name, enums by name, repeated fields as lists.
py::object message_to_py(const pb::Message& msg);

py::object field_value(const pb::Message& msg, const pb::FieldDescriptor* f, int index) {
  const pb::Reflection* r = msg.GetReflection();
  const bool rep = f->is_repeated();
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_INT32: return py::int_(rep ? r->GetRepeatedInt32(msg, f, index) : r->GetInt32(msg, f));
    case pb::FieldDescriptor::CPPTYPE_INT64: return py::int_(rep ? r->GetRepeatedInt64(msg, f, index) : r->GetInt64(msg, f));
    case pb::FieldDescriptor::CPPTYPE_UINT32: return py::int_(rep ? r->GetRepeatedUInt32(msg, f, index) : r->GetUInt32(msg, f));
    case pb::FieldDescriptor::CPPTYPE_UINT64: return py::int_(rep ? r->GetRepeatedUInt64(msg, f, index) : r->GetUInt64(msg, f));
    case pb::FieldDescriptor::CPPTYPE_DOUBLE: return py::float_(rep ? r->GetRepeatedDouble(msg, f, index) : r->GetDouble(msg, f));
    case pb::FieldDescriptor::CPPTYPE_FLOAT: return py::float_(rep ? r->GetRepeatedFloat(msg, f, index) : r->GetFloat(msg, f));
    case pb::FieldDescriptor::CPPTYPE_BOOL: return py::bool_(rep ? r->GetRepeatedBool(msg, f, index) : r->GetBool(msg, f));
    case pb::FieldDescriptor::CPPTYPE_ENUM:
      return py::str((rep ? r->GetRepeatedEnum(msg, f, index) : r->GetEnum(msg, f))->name());
    case pb::FieldDescriptor::CPPTYPE_STRING: {
      const std::string s = rep ? r->GetRepeatedString(msg, f, index) : r->GetString(msg, f);
      if (f->type() == pb::FieldDescriptor::TYPE_BYTES) return py::bytes(s);
      return py::str(s);
    }
    case pb::FieldDescriptor::CPPTYPE_MESSAGE:
      return message_to_py(rep ? r->GetRepeatedMessage(msg, f, index) : r->GetMessage(msg, f));
  }
  return py::none();
}

py::object message_to_py(const pb::Message& msg) {
  py::dict d;
  const pb::Descriptor* desc = msg.GetDescriptor();
  const pb::Reflection* r = msg.GetReflection();
  for (int i = 0; i < desc->field_count(); ++i) {
    const pb::FieldDescriptor* f = desc->field(i);
    if (f->is_repeated()) {
      py::list items;
      for (int k = 0; k < r->FieldSize(msg, f); ++k) items.append(field_value(msg, f, k));
      d[py::str(f->name())] = items;
    } else if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE && !r->HasField(msg, f)) {
      d[py::str(f->name())] = py::none();
    } else {
      d[py::str(f->name())] = field_value(msg, f, 0);
    }
  }
  return d;
}

// A spec in protobuf's JSON mapping (a dict or its JSON text) -> JobSpec; refused with the
// JSON parser's account, as `mapfw submit --spec FILE` refuses a file.
v1::JobSpec spec_from_py(const py::handle& spec, const std::string& what) {
  std::string text = py::isinstance<py::str>(spec) ? spec.cast<std::string>()
                                                    : py::module_::import("json").attr("dumps")(spec).cast<std::string>();
  v1::JobSpec out;
  const auto status = pb::util::JsonStringToMessage(text, &out);
  if (!status.ok()) throw py::value_error(what + ": not a JobSpec: " + status.ToString());
  return out;
}

py::object spec_to_py(const v1::JobSpec& spec) {
  std::string text;
  pb::util::JsonPrintOptions o;
  o.preserve_proto_field_names = true;
  (void)pb::util::MessageToJsonString(spec, &text, o);
  return py::module_::import("json").attr("loads")(text);
}

std::vector<v1::JobSpec> specs_from_py(const py::handle& specs) {
  std::vector<v1::JobSpec> out;
  if (py::isinstance<py::dict>(specs) || py::isinstance<py::str>(specs)) {
    out.push_back(spec_from_py(specs, "spec"));
  } else {
    int i = 0;
    for (const py::handle& s : specs) out.push_back(spec_from_py(s, "specs[" + std::to_string(i++) + "]"));
  }
  return out;
}

py::list rows_to_py(const std::vector<v1::EpisodeRow>& rows) {
  py::list out;
  for (const auto& row : rows) out.append(message_to_py(row));
  return out;
}

py::dict outcome_to_py(const client::JobOutcome& job) {
  py::dict d;
  d["job_id"] = job.job_id;
  d["spec"] = spec_to_py(job.spec);
  d["status"] = message_to_py(job.status);
  d["rows"] = rows_to_py(job.rows);
  return d;
}

// Runs `work` with the GIL released and Ctrl-C honoured: `check`, called by the work on every
// poll, throws once Ctrl-C came.
template <class Work>
void interruptible(Work&& work) {
  InterruptScope interrupt;
  {
    py::gil_scoped_release release;
    try {
      work();
    } catch (const std::exception&) {
      if (!InterruptScope::interrupted()) throw;
    }
  }
  interrupt.finish();
}

void throw_if_interrupted() {
  if (InterruptScope::interrupted()) throw std::runtime_error("interrupted");
}

// Progress callbacks come from C++ without the GIL; the user's Python callable gets the statuses.
std::function<void(const std::vector<v1::JobStatus>&)> progress_of(const py::object& progress) {
  if (progress.is_none()) return {};
  return [progress](const std::vector<v1::JobStatus>& statuses) {
    py::gil_scoped_acquire gil;
    py::list list;
    for (const auto& s : statuses) list.append(message_to_py(s));
    progress(list);
  };
}

// The statuses of one job's watch stream (Client::watch) as a Python iterator. The stream is read
// by a thread of its own; an iterator dropped early lets that thread finish at the stream's next
// update (it then stops reading).
class WatchIterator {
 public:
  WatchIterator(std::shared_ptr<client::Client> c, int64_t job, int interval_ms) : state_(std::make_shared<State>()) {
    std::thread([state = state_, c = std::move(c), job, interval_ms] {
      try {
        c->watch(job, interval_ms, [&](const v1::JobStatus& s) {
          std::lock_guard lock(state->mutex);
          if (state->abandoned) throw Abandoned{};
          state->queue.push_back(s);
          state->ready.notify_all();
        });
      } catch (const Abandoned&) {
      } catch (...) {
        std::lock_guard lock(state->mutex);
        state->error = std::current_exception();
      }
      std::lock_guard lock(state->mutex);
      state->finished = true;
      state->ready.notify_all();
    }).detach();
  }
  WatchIterator(WatchIterator&&) = default;  // (moved into Python's object: the moved-from one holds no state)
  WatchIterator(const WatchIterator&) = delete;
  ~WatchIterator() {
    if (!state_) return;
    std::lock_guard lock(state_->mutex);
    state_->abandoned = true;
  }
  py::object next() {
    v1::JobStatus status;
    bool have = false;
    std::exception_ptr error;
    interruptible([&] {
      std::unique_lock lock(state_->mutex);
      while (state_->queue.empty() && !state_->finished) {
        state_->ready.wait_for(lock, std::chrono::milliseconds(50));
        throw_if_interrupted();
      }
      if (!state_->queue.empty()) {
        status = std::move(state_->queue.front());
        state_->queue.pop_front();
        have = true;
      } else {
        error = state_->error;
      }
    });
    if (have) return message_to_py(status);
    if (error) std::rethrow_exception(error);
    throw py::stop_iteration();
  }

 private:
  struct Abandoned {};
  struct State {
    std::mutex mutex;
    std::condition_variable ready;
    std::deque<v1::JobStatus> queue;
    bool finished = false, abandoned = false;
    std::exception_ptr error;
  };
  std::shared_ptr<State> state_;
};

class Client {
 public:
  Client(const std::string& address, const std::string& token, const std::string& token_file,
         const std::string& tls_ca, int timeout_ms) {
    client::ClientOptions o;
    o.coordinator = address;
    o.token = token.empty() ? proto::load_token(token_file) : token;
    o.tls.ca_file = tls_ca;
    o.timeout_ms = timeout_ms;
    client_ = std::make_shared<client::Client>(o);
  }
  explicit Client(std::shared_ptr<client::Client> c) : client_(std::move(c)) {}

  int64_t submit(const py::handle& spec, const std::string& model) {
    const v1::JobSpec s = spec_from_py(spec, "spec");
    // Uploads the model and names it in the job's solvers.
    return without_gil([&] { return client::submit_jobs(*client_, {s}, model); }).front().job_id;
  }
  py::object status(int64_t job) {
    return message_to_py(without_gil([&] { return client_->get(job); }));
  }
  py::list jobs(int limit) {
    py::list out;
    for (const auto& s : without_gil([&] { return client_->list(limit); })) out.append(message_to_py(s));
    return out;
  }
  py::object cancel(int64_t job) {
    return message_to_py(without_gil([&] { return client_->cancel(job); }));
  }
  py::list results(int64_t job) {
    return rows_to_py(without_gil([&] { return client_->results(job); }));
  }
  py::object upload_model(const std::string& path) {
    return message_to_py(without_gil([&] { return client_->upload_model(path); }));
  }
  WatchIterator watch(int64_t job, int interval_ms) { return WatchIterator(client_, job, interval_ms); }
  // Submits every spec, then waits for all of them (the client layer's run_jobs), Ctrl-C honoured.
  py::list run(const py::handle& specs, const std::string& model, const py::object& progress,
               const std::function<void()>& check) {
    const auto all = specs_from_py(specs);
    std::vector<client::JobOutcome> jobs;
    client::RunJobsOptions o;
    o.model_path = model;
    o.progress = progress_of(progress);
    o.check = [check] {
      throw_if_interrupted();
      if (check) check();
    };
    interruptible([&] { jobs = client::run_jobs(*client_, all, o); });
    py::list out;
    for (const auto& j : jobs) out.append(outcome_to_py(j));
    return out;
  }
  const std::shared_ptr<client::Client>& raw() const { return client_; }

 private:
  std::shared_ptr<client::Client> client_;
};

// embedded(...): a coordinator on loopback and N worker processes while the object lives.
class Embedded {
 public:
  Embedded(int workers, int worker_threads, const std::string& db, const std::string& worker_program) {
    embedded::EmbeddedOptions o;
    o.workers = workers;
    o.worker_threads = worker_threads;
    o.db_path = db;
    o.worker_program = worker_program;
    py::gil_scoped_release release;
    service_ = std::make_unique<embedded::LocalService>(o);
    client_ = std::make_shared<client::Client>(client::ClientOptions{service_->address(), service_->token(), {}, 15000});
    // The database may hold jobs of earlier runs: only the jobs this block submits are its own.
    for (const auto& job : client_->list(1 << 20)) earlier_.insert(job.job_id());
    db_path_ = service_->db_path();
    service_->start_workers();
  }
  Client client() const { return Client(client_); }
  py::list run(const py::handle& specs, const std::string& model, const py::object& progress) {
    if (!service_) throw std::runtime_error("the embedded service has stopped");
    return Client(client_).run(specs, model, progress, [this] {
      if (service_->workers_alive() == 0) throw std::runtime_error("every worker process exited before the jobs ended");
    });
  }
  // The end of the `with` block (or stop()): jobs of this block that have not ended are
  // cancelled rather than left queued in the database, where the next run on the same file
  // would pick them up without being asked (Ctrl-C in service.run, an exception, or a block
  // that submitted and did not wait). The rows they stored are kept; a warning names them.
  void stop() {
    if (!service_) return;
    std::vector<int64_t> cancelled;
    {
      py::gil_scoped_release release;
      try {
        for (const auto& job : client_->list(1 << 20))
          if (!earlier_.count(job.job_id()) && !client::job_finished(job.state())) {
            client_->cancel(job.job_id());
            cancelled.push_back(job.job_id());
          }
      } catch (const std::exception&) {
        // The coordinator is ours and in this process; if it cannot answer, stopping it is all that is left.
      }
      service_->stop();
    }
    service_.reset();
    if (!cancelled.empty()) {
      std::string ids;
      for (int64_t id : cancelled) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
      const std::string message = "mapfw.embedded: job(s) " + ids +
                                  " had not ended when the service stopped and were cancelled; the rows they stored are kept"
                                  " in " + db_path_;
      if (PyErr_WarnEx(PyExc_RuntimeWarning, message.c_str(), 1) != 0) throw py::error_already_set();
    }
  }
  const embedded::LocalService& service() const {
    if (!service_) throw std::runtime_error("the embedded service has stopped");
    return *service_;
  }
  int workers_alive() { return service_ ? service_->workers_alive() : 0; }

 private:
  std::unique_ptr<embedded::LocalService> service_;
  std::shared_ptr<client::Client> client_;
  std::set<int64_t> earlier_;
  std::string db_path_;
};

py::dict run_embedded(const py::handle& specs, int workers, int worker_threads, const std::string& db,
                      const std::string& model, const std::string& worker_program, const py::object& progress) {
  const auto all = specs_from_py(specs);
  embedded::EmbeddedOptions o;
  o.workers = workers;
  o.worker_threads = worker_threads;
  o.db_path = db;
  o.model_path = model;
  o.worker_program = worker_program;
  o.progress = progress_of(progress);
  o.interrupted = &InterruptScope::interrupted;  // the run's jobs cancelled, the rows so far kept
  embedded::EmbeddedResult result;
  interruptible([&] { result = embedded::run_embedded(all, o); });
  py::dict d;
  d["db_path"] = result.db_path;
  py::list jobs;
  for (const auto& j : result.jobs) jobs.append(outcome_to_py(j));
  d["jobs"] = jobs;
  return d;
}

py::object eval_spec(const std::vector<MapPtr>& maps, const std::vector<int>& agents, const std::vector<std::string>& solvers,
                     const std::vector<uint64_t>& seeds, int horizon, const std::string& name, const std::string& family,
                     bool finish, int time_limit_ms, int shard_size) {
  client::EvalJob job;
  job.name = name;
  job.family = family;
  for (const auto& m : maps) job.maps.push_back(m->spec());
  job.agents = agents;
  job.seeds = seeds;
  job.solvers = solvers;
  job.horizon = horizon;
  job.finish = finish;
  job.time_limit_ms = time_limit_ms;
  job.shard_size = shard_size;
  return spec_to_py(client::make_eval_spec(job));
}

}  // namespace

void bind_service(py::module_& m) {
  static py::exception<client::RpcError> rpc_error(m, "RpcError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const client::RpcError& e) {
      py::object err = py::reinterpret_borrow<py::object>(rpc_error)(e.what());
      err.attr("code") = static_cast<int>(e.code());
      err.attr("exit_code") = exit_status(client::exit_code_for(e.code()));  // what the CLI would exit with
      PyErr_SetObject(rpc_error.ptr(), err.ptr());
    }
  });

  py::class_<WatchIterator>(m, "WatchIterator")
      .def("__iter__", [](WatchIterator& self) -> WatchIterator& { return self; })
      .def("__next__", &WatchIterator::next);

  py::class_<Client>(m, "Client", "A client of a running coordinator (the Jobs service).")
      .def(py::init<const std::string&, const std::string&, const std::string&, const std::string&, int>(),
           py::arg("address"), py::arg("token") = "", py::arg("token_file") = "", py::arg("tls_ca") = "",
           py::arg("timeout_ms") = 15000,
           "address: HOST:PORT. The token: `token`, else the file `token_file`, else $MAPFW_TOKEN (as the CLI).")
      .def("submit", &Client::submit, py::arg("spec"), py::arg("model") = "",
           "Submit a job (a dict or JSON text of mapfw.v1.JobSpec in protobuf's JSON mapping); model: a weight file, "
           "uploaded and named in the job's MAPF-World solvers. Returns the job id.")
      .def("status", &Client::status, py::arg("job"))
      .def("jobs", &Client::jobs, py::arg("limit") = 100)
      .def("cancel", &Client::cancel, py::arg("job"))
      .def("results", &Client::results, py::arg("job"), "The job's episode rows as dicts, in episode order of arrival.")
      .def("upload_model", &Client::upload_model, py::arg("path"))
      .def("watch", &Client::watch, py::arg("job"), py::arg("interval_ms") = 500,
           "An iterator of the job's statuses, one per change, until it ends.")
      .def("run", &Client::run, py::arg("specs"), py::arg("model") = "", py::arg("progress") = py::none(),
           py::arg("check") = std::function<void()>{},
           "Submit every spec and wait for all of them: a list of {job_id, spec, status, rows}.");

  py::class_<Embedded>(m, "EmbeddedService", "embedded mode's coordinator on loopback and its worker processes.")
      .def(py::init<int, int, const std::string&, const std::string&>(), py::arg("workers") = 2,
           py::arg("worker_threads") = 1, py::arg("db") = "", py::arg("worker_program") = "")
      .def_property_readonly("client", &Embedded::client)
      .def_property_readonly("address", [](const Embedded& self) { return self.service().address(); })
      .def_property_readonly("token", [](const Embedded& self) { return self.service().token(); })
      .def_property_readonly("db_path", [](const Embedded& self) { return self.service().db_path(); })
      .def("workers_alive", &Embedded::workers_alive)
      .def("run", &Embedded::run, py::arg("specs"), py::arg("model") = "", py::arg("progress") = py::none())
      .def("stop", &Embedded::stop)
      .def("__enter__", [](Embedded& self) -> Embedded& { return self; })
      .def("__exit__", [](Embedded& self, const py::object&, const py::object&, const py::object&) { self.stop(); });

  m.def("run_embedded", &run_embedded, py::arg("specs"), py::arg("workers") = 2, py::arg("worker_threads") = 1,
        py::arg("db") = "", py::arg("model") = "", py::arg("worker_program") = "", py::arg("progress") = py::none(),
        "embedded mode (`mapfw eval --workers N`): every spec run as one job by a coordinator in this process and N "
        "worker processes; returns {db_path, jobs: [{job_id, spec, status, rows}]}.");
  m.def("eval_spec", &eval_spec, py::arg("maps"), py::arg("agents"), py::arg("solvers"),
        py::arg("seeds") = std::vector<uint64_t>{0}, py::arg("horizon") = 128, py::arg("name") = "eval",
        py::arg("family") = "custom", py::arg("finish") = false, py::arg("time_limit_ms") = 0, py::arg("shard_size") = 16,
        "The eval job spec of `mapfw eval`'s runs (the maps travel with the job), as a dict.");
}

}  // namespace mapfw::python
