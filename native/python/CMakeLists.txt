# pybind11 module depict_native._core, once for the build's Python and once
# for each interpreter in DEPICT_EXTRA_PYTHONS (the packages ship one wheel
# per Blender Python: CPython 3.11 for Blender 4.2-5.0, 3.13 for 5.1 on).
# Prefer PyPI's pybind11 (numpy 2 support) over Debian's 2.10.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
  OUTPUT_VARIABLE _pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
find_package(pybind11 2.12 CONFIG REQUIRED HINTS "${_pybind11_dir}")

set(DEPICT_EXTRA_PYTHONS "" CACHE STRING
  "Further CPython interpreters to build depict_native._core for (a list)")

file(GLOB depict_bind_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# __build_id__, a hash of the native sources (tools/build_id.py), remade on
# every build; the staged or packaged add-on records the one of its sources
# and refuses a module built from others (addon/depict/native.py).
file(GLOB_RECURSE depict_build_id_inputs CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/native/include/* ${PROJECT_SOURCE_DIR}/native/src/* ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(FILTER depict_build_id_inputs EXCLUDE REGEX "__pycache__")
set(depict_build_id_header "${CMAKE_CURRENT_BINARY_DIR}/generated/depict_build_id.h")
add_custom_command(OUTPUT "${depict_build_id_header}"
  COMMAND "${Python_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/tools/build_id.py"
    --native "${PROJECT_SOURCE_DIR}/native" --header "${depict_build_id_header}"
  DEPENDS ${depict_build_id_inputs} "${PROJECT_SOURCE_DIR}/native/CMakeLists.txt"
    "${PROJECT_SOURCE_DIR}/tools/build_id.py"
  COMMENT "Native build identifier" VERBATIM)
add_custom_target(depict_build_id DEPENDS "${depict_build_id_header}")

# One extension module `target` against `include_dir`'s Python.h, named
# _core<suffix> in <output_dir>/depict_native (with the package's
# __init__.py), or installed into depict_native by scikit-build-core.
# Link-time optimisation through CMake's own flags (-flto=auto with GCC)
# rather than pybind11's plain -flto, whose serial LTRANS step prints a
# warning on every link.
function(depict_add_core_module target include_dir suffix output_dir)
  add_library(${target} MODULE ${depict_bind_sources})
  target_include_directories(${target} SYSTEM PRIVATE "${include_dir}")
  target_link_libraries(${target} PRIVATE pybind11::headers depict_core depict_warnings)
  target_compile_definitions(${target} PRIVATE DEPICT_VERSION_STRING="${PROJECT_VERSION}")
  target_include_directories(${target} PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated")
  add_dependencies(${target} depict_build_id)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME _core SUFFIX "${suffix}"
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON INTERPROCEDURAL_OPTIMIZATION ON)
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux" AND CMAKE_SYSTEM_PROCESSOR STREQUAL "x86_64")
    target_link_options(${target} PRIVATE "LINKER:--wrap=hypot")  # glibc_compat.cpp
    # Its .symver directive names a versioned symbol for the assembler:
    # a plain object file, not LTO bytecode.
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/glibc_compat.cpp PROPERTIES COMPILE_OPTIONS -fno-lto)
  endif()
  if(CMAKE_BUILD_TYPE MATCHES "^(Release|MinSizeRel)$")
    add_custom_command(TARGET ${target} POST_BUILD COMMAND ${CMAKE_STRIP} -x $<TARGET_FILE:${target}>)
  endif()
  if(SKBUILD)
    install(TARGETS ${target} DESTINATION depict_native)
  else()
    set(package "${output_dir}/depict_native")
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${package}")
    configure_file(${CMAKE_CURRENT_SOURCE_DIR}/depict_native/__init__.py "${package}/__init__.py" COPYONLY)
  endif()
endfunction()

# The build's Python: build/python/depict_native is importable as is.
depict_add_core_module(_core "${Python_INCLUDE_DIRS}" "${PYTHON_MODULE_EXTENSION}"
  "${PROJECT_BINARY_DIR}/python")

# The others: build/python-cp<XY>/depict_native.
set(_describe "import sys, sysconfig\nprint('cp%d%d' % sys.version_info[:2])\nprint(sysconfig.get_paths()['include'])\nprint(sysconfig.get_config_var('EXT_SUFFIX'))")
set(DEPICT_EXTRA_PYTHON_TAGS "" CACHE INTERNAL "")
foreach(interpreter IN LISTS DEPICT_EXTRA_PYTHONS)
  depict_python_lines("${interpreter}" "${_describe}" _description
    "DEPICT_EXTRA_PYTHONS: ${interpreter} does not run")
  list(GET _description 0 _tag)
  list(GET _description 1 _include)
  list(GET _description 2 _suffix)
  if(NOT EXISTS "${_include}/Python.h")
    message(FATAL_ERROR "DEPICT_EXTRA_PYTHONS: ${interpreter} has no Python.h in ${_include}")
  endif()
  depict_add_core_module(_core_${_tag} "${_include}" "${_suffix}" "${PROJECT_BINARY_DIR}/python-${_tag}")
  list(APPEND DEPICT_EXTRA_PYTHON_TAGS ${_tag})
endforeach()
set(DEPICT_EXTRA_PYTHON_TAGS "${DEPICT_EXTRA_PYTHON_TAGS}" CACHE INTERNAL "")
