// Entry point of depict_native._core. Each area binds itself in its own
// bind_<area>.cpp; this file only calls them in order and names the build.
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "depict_build_id.h"  // DEPICT_BUILD_ID, made by tools/build_id.py

#ifndef DEPICT_VERSION_STRING
#define DEPICT_VERSION_STRING "unknown"
#endif

PYBIND11_MODULE(_core, m) {
  m.doc() = "Depict native geometry core";
  m.attr("__version__") = DEPICT_VERSION_STRING;
  m.attr("__build_id__") = DEPICT_BUILD_ID;  // what addon/depict/native.py checks
  depict::python::bind_common(m);
  depict::python::bind_geometry(m);
  depict::python::bind_annotate(m);
  depict::python::bind_touch(m);
  depict::python::bind_solver(m);
  depict::python::bind_texture(m);
  depict::python::bind_shading(m);
}
