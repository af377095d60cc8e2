cmake_minimum_required(VERSION 3.20)

# The version lives in pyproject.toml only; scikit-build-core passes it in,
# the development build reads it from the file.
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(DEPICT_VERSION "${SKBUILD_PROJECT_VERSION}")
else()
  file(READ "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _pyproject)
  string(REGEX MATCH "\nversion = \"([0-9.]+)\"" _ "${_pyproject}")
  set(DEPICT_VERSION "${CMAKE_MATCH_1}")
endif()

project(depict VERSION ${DEPICT_VERSION} LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DEPICT_BUILD_PYTHON "Build the pybind11 module depict_native._core" ON)
option(DEPICT_BUILD_TESTS "Build the GoogleTest suite and register every test with CTest" ON)
option(DEPICT_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(DEPICT_SANITIZE "Build native code and tests with ASan and UBSan" OFF)
option(DEPICT_WERROR "Treat compiler warnings as errors" ON)

if(DEPICT_BUILD_TESTS)
  enable_testing()
endif()

# Sets `out` to the lines `script` (Python source) prints when `interpreter`
# runs it; a failing run stops the configuration with `failure`.
function(depict_python_lines interpreter script out failure)
  execute_process(COMMAND "${interpreter}" -c "${script}" RESULT_VARIABLE failed
    OUTPUT_VARIABLE lines OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(failed)
    message(FATAL_ERROR "${failure}")
  endif()
  string(REPLACE "\n" ";" lines "${lines}")
  set(${out} "${lines}" PARENT_SCOPE)
endfunction()

add_subdirectory(native)

# The staged Blender add-on (not part of the wheel build).
if(DEPICT_BUILD_PYTHON AND NOT DEPICT_SANITIZE AND NOT SKBUILD)
  add_subdirectory(addon)
endif()

if(DEPICT_BUILD_TESTS AND DEPICT_BUILD_PYTHON AND NOT DEPICT_SANITIZE)
  add_subdirectory(tests)
endif()
