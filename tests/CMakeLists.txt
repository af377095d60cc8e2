# Python-side tests, all registered with CTest so that one `ctest` runs
# everything. Native GoogleTest cases are registered in native/CMakeLists.txt.
#
#   tests/native/   pytest on depict_native, in the build's Python
#   tests/blender/  pytest inside Blender 3.4 (binary) and inside bpy (PyPI)
#   tests/gui/      a real Blender window under Xvfb, driven by simulated events

set(DEPICT_PYTHONPATH "${PROJECT_BINARY_DIR}/python")

add_test(NAME python.bindings
  COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/native)
set_tests_properties(python.bindings PROPERTIES
  ENVIRONMENT "PYTHONPATH=${DEPICT_PYTHONPATH}" LABELS python)
