// Python bindings of depict/common: the cancellation token of long work.
//
//   token = depict_native.CancelToken()
//   worker thread:  builder.build(model, cancel=token)   (the GIL released)
//   main thread:    token.progress; token.cancel()
//   worker thread:  raises depict_native.Cancelled (an Exception, not a ValueError)
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "depict/common/cancellation.h"

namespace py = pybind11;

namespace depict::python {

void bind_common(py::module_& m) {
  py::register_exception<Cancelled>(m, "Cancelled", PyExc_Exception);
  py::class_<CancelToken>(m, "CancelToken",
                          "Shared by long native work and the thread that watches it (cancellation.h): "
                          "cancel() from any thread stops the work at its next loop point with Cancelled.")
      .def(py::init<>())
      .def("cancel", &CancelToken::cancel)
      .def("reset", &CancelToken::reset, "Not cancelled, progress 0.")
      .def_property_readonly("cancelled", &CancelToken::cancelled)
      .def_property("progress", &CancelToken::progress, &CancelToken::set_progress,
                    "Fraction of the current work done, in [0, 1] (what it counts: each entry point's doc).");
}

}  // namespace depict::python
