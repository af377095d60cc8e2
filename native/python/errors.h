// The one exception translator of the bindings.
//
// Every error class of the native core carries a Kind and has a
// to_string(Kind) in its namespace ("not_a_disk", "misses_mesh", ...).
// register_error<E> makes E the Python exception <module>.<name>, a subclass
// of `base`, raised with the C++ message and that name as its `kind`:
//
//   register_error<texture::TextureError>(m, "TextureError", PyExc_ValueError);
//   ...
//   except depict_native.texture.TextureError as e: e.kind == "not_a_disk"
#pragma once

#include <exception>

#include <pybind11/pybind11.h>

namespace depict::python {

template <typename Error>
void register_error(pybind11::module_& m, const char* name, PyObject* base) {
  // Stored the way pybind11 recommends, so that it outlives no interpreter.
  PYBIND11_CONSTINIT static pybind11::gil_safe_call_once_and_store<pybind11::object> error_type;
  error_type.call_once_and_store_result(
      [&]() { return pybind11::object(pybind11::exception<Error>(m, name, base)); });
  pybind11::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      const pybind11::object& type = error_type.get_stored();
      pybind11::object instance = type(e.what());
      instance.attr("kind") = to_string(e.kind());
      PyErr_SetObject(type.ptr(), instance.ptr());
    }
  });
}

}  // namespace depict::python
