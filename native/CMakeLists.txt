# Native core of Depict: pure C++ geometry (no Python, no Blender headers),
# a thin pybind11 module on top, GoogleTest tests and Google Benchmarks.
#
# Layout, one folder per area (geometry, texture, shading, annotate, ...):
#   include/depict/<area>/*.h    public contracts
#   src/<area>/*.cpp             implementations  -> library depict_core
#   tests/<area>/*_test.cpp      GoogleTest       -> binary depict_native_tests
#   bench/*_bench.cpp            Google Benchmark -> binary depict_bench
#   python/bind_<area>.cpp       pybind11         -> module depict_native._core

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(Threads REQUIRED)
# Multi-touch input (include/depict/touch): libevdev reads /dev/input/event*.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBEVDEV REQUIRED IMPORTED_TARGET libevdev)

# Debian's SuiteSparse 5 ships no CMake config.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
add_library(depict_cholmod INTERFACE)
target_include_directories(depict_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(depict_cholmod INTERFACE ${CHOLMOD_LIBRARY})

add_library(depict_warnings INTERFACE)
target_compile_options(depict_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wconversion -Wno-sign-conversion $<$<BOOL:${DEPICT_WERROR}>:-Werror>)

add_library(depict_sanitizers INTERFACE)
if(DEPICT_SANITIZE)
  target_compile_options(depict_sanitizers INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=all -fno-omit-frame-pointer -g1 -O1)
  target_link_options(depict_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

file(GLOB_RECURSE depict_core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(depict_core STATIC ${depict_core_sources})
target_include_directories(depict_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Eigen, OpenMesh and CHOLMOD headers are third party: keep their warnings out.
get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
get_target_property(_om_inc OpenMeshCore INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(depict_core SYSTEM PUBLIC ${_eigen_inc} ${_om_inc})
target_compile_definitions(depict_core PUBLIC _USE_MATH_DEFINES)
target_link_libraries(depict_core
  PUBLIC Eigen3::Eigen OpenMeshCore depict_cholmod PkgConfig::LIBEVDEV Threads::Threads depict_sanitizers ${CMAKE_DL_LIBS}
  PRIVATE depict_warnings)

if(DEPICT_BUILD_PYTHON AND NOT DEPICT_SANITIZE)
  add_subdirectory(python)
endif()

if(DEPICT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB_RECURSE depict_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
  add_executable(depict_native_tests ${depict_test_sources})
  target_include_directories(depict_native_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_link_libraries(depict_native_tests PRIVATE depict_core depict_warnings GTest::gtest_main GTest::gmock)
  set(_prefix "native.")
  if(DEPICT_SANITIZE)
    set(_prefix "native_sanitized.")
  endif()
  gtest_discover_tests(depict_native_tests TEST_PREFIX "${_prefix}" DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS native)
endif()

if(DEPICT_BUILD_BENCHMARKS AND NOT DEPICT_SANITIZE)
  find_package(benchmark REQUIRED)
  file(GLOB depict_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
  if(depict_bench_sources)
    add_executable(depict_bench ${depict_bench_sources})
    target_include_directories(depict_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    target_link_libraries(depict_bench PRIVATE depict_core depict_warnings benchmark::benchmark_main)
  endif()
endif()
