// One bind_<area> per native area; module.cpp calls each once.
#pragma once

#include <pybind11/pybind11.h>

namespace depict::python {

void bind_common(pybind11::module_& m);
void bind_geometry(pybind11::module_& m);
void bind_annotate(pybind11::module_& m);
void bind_touch(pybind11::module_& m);
void bind_solver(pybind11::module_& m);
void bind_texture(pybind11::module_& m);
void bind_shading(pybind11::module_& m);

}  // namespace depict::python
