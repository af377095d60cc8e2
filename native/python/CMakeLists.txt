# pybind11 module depict_native._core. Prefer PyPI's pybind11 (numpy 2
# support) over Debian's 2.10.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
  OUTPUT_VARIABLE _pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
find_package(pybind11 2.12 CONFIG REQUIRED HINTS "${_pybind11_dir}")

# Link-time optimisation through CMake's own flags (-flto=auto with GCC)
# rather than pybind11's plain -flto, whose serial LTRANS step prints a
# warning on every link. pybind11 skips its own when this is defined.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)

file(GLOB depict_bind_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core ${depict_bind_sources})
target_link_libraries(_core PRIVATE depict_core depict_warnings)
target_compile_definitions(_core PRIVATE DEPICT_VERSION_STRING="${PROJECT_VERSION}")

if(SKBUILD)
  install(TARGETS _core DESTINATION depict_native)
else()
  # Development tree: build/python/depict_native is importable as is.
  set(_pkg_dir "${PROJECT_BINARY_DIR}/python/depict_native")
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${_pkg_dir}")
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/depict_native/__init__.py "${_pkg_dir}/__init__.py" COPYONLY)
endif()
