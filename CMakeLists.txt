cmake_minimum_required(VERSION 3.25)
project(sacrwb VERSION 0.1.0 DESCRIPTION "Risk-aware SAC for unsignalized intersections"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SACRWB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SACRWB_BUILD_BENCH "Build the Google Benchmark programs" ON)
# The SUMO backend (docs/sumo.md) needs libsumo (Debian `sumo`); on by default when
# found. Without it `--backend sumo` is a clear error and the SUMO tests are not built.
find_path(SUMO_INCLUDE_DIR libsumo/libsumo.h)
find_library(SUMO_LIBRARY sumocpp)
if(SUMO_INCLUDE_DIR AND SUMO_LIBRARY)
  set(SACRWB_SUMO_FOUND ON)
else()
  set(SACRWB_SUMO_FOUND OFF)
endif()
option(SACRWB_WITH_SUMO "Build the SUMO backend on libsumo" ${SACRWB_SUMO_FOUND})
if(SACRWB_WITH_SUMO AND NOT SACRWB_SUMO_FOUND)
  message(FATAL_ERROR "SACRWB_WITH_SUMO is on but libsumo was not found (install `sumo`)")
endif()
set(SACRWB_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")
option(SACRWB_WERROR "Treat compiler warnings as errors (the test script and CI turn it on)" OFF)
# libFuzzer harnesses (fuzz/, docs/checkpoints.md): clang only; every target is then built with
# coverage instrumentation for the fuzzer (scripts/sanitize.sh, scripts/fuzz.sh).
option(SACRWB_FUZZ "Build the libFuzzer harnesses of fuzz/ (needs clang)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Warnings and sanitizers travel with every sacrwb target through this interface library.
add_library(sacrwb_options INTERFACE)
target_compile_options(sacrwb_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wno-unused-parameter)
if(SACRWB_WERROR)
  target_compile_options(sacrwb_options INTERFACE -Werror)
endif()
if(SACRWB_SANITIZE)
  # Every report is an error: a sanitizer finding fails the test or stops the fuzzer.
  target_compile_options(sacrwb_options INTERFACE -fsanitize=${SACRWB_SANITIZE}
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(sacrwb_options INTERFACE -fsanitize=${SACRWB_SANITIZE})
endif()
if(SACRWB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SACRWB_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  target_compile_options(sacrwb_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

# The Python module (python/): Debian's pybind11 and its Python; not in sanitizer or fuzzer
# builds (the interpreter would need the sanitizer runtime preloaded).
find_program(SACRWB_PYTHON_EXECUTABLE python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SACRWB_PYTHON_EXECUTABLE AND NOT DEFINED PYTHON_EXECUTABLE)
  set(PYTHON_EXECUTABLE ${SACRWB_PYTHON_EXECUTABLE})  # the one Debian's numpy and pytest serve
endif()
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND AND SACRWB_PYTHON_EXECUTABLE AND NOT SACRWB_SANITIZE AND NOT SACRWB_FUZZ)
  set(SACRWB_PYTHON_DEFAULT ON)
else()
  set(SACRWB_PYTHON_DEFAULT OFF)
endif()
option(SACRWB_PYTHON "Build the sacrwb Python module into build/python" ${SACRWB_PYTHON_DEFAULT})
if(SACRWB_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the libraries are linked into a shared module
  # Executables reuse the libraries' precompiled LibTorch header, which needs the same -fPIC.
  set(CMAKE_CXX_COMPILE_OPTIONS_PIE ${CMAKE_CXX_COMPILE_OPTIONS_PIC})
endif()
# LibTorch (Debian libtorch-dev); imported here so tests and benchmarks see its targets.
find_package(Torch REQUIRED)
add_subdirectory(src)
if(SACRWB_BUILD_TESTS)
  enable_testing()
endif()
if(SACRWB_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)
include(cmake/package.cmake)
if(SACRWB_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SACRWB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SACRWB_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()
