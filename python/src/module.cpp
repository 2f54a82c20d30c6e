// The `mapfw` Python module (docs/python.md): thin bindings over the C++ layers, one
// file per layer. Bad input raises the same messages the CLI prints (after "mapfw: ").
#include "common.hpp"
#include "interrupt.hpp"
#include "mapfw/core/errors.hpp"

PYBIND11_MODULE(_mapfw, m) {
  namespace py = pybind11;
  m.doc() = "mapfw: MAPF-World's C++ core from Python (maps, simulator, LaCAM*/PIBT, MAPF-GPT tokens, model, service).";
  // InputError (a file, line or field of the user's input) is a ValueError that keeps where it came from.
  static py::exception<mapfw::InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const mapfw::InputError& e) {
      py::object err = py::reinterpret_borrow<py::object>(input_error)(e.what());
      err.attr("source") = e.source();
      err.attr("line") = e.line();
      PyErr_SetObject(input_error.ptr(), err.ptr());
    }
  });
  mapfw::python::remember_main_thread();
  mapfw::python::bind_maps(m);
  mapfw::python::bind_env(m);
  mapfw::python::bind_solve(m);
  mapfw::python::bind_tokens(m);
#ifdef MAPFW_PYTHON_MODEL
  mapfw::python::bind_model(m);
#endif
#ifdef MAPFW_PYTHON_SERVICE
  mapfw::python::bind_eval(m);
  mapfw::python::bind_service(m);
#endif
}
