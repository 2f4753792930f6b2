cmake_minimum_required(VERSION 3.22)
project(recal VERSION 0.1.0 DESCRIPTION "Markerless extrinsic recalibration of depth + IR cameras" LANGUAGES CXX)

# Release unless the user chose; never override an explicit choice or a multi-config generator.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RECAL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RECAL_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(RECAL_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(RECAL_BUILD_PEERS "Build bench/peers against PCL and Open3D" OFF)
set(RECAL_SANITIZE "" CACHE STRING "Sanitizers to build with: '', 'address;undefined' or 'thread'")
set(RECAL_TEST_COMPILE_OPTIONS "" CACHE STRING
    "Extra compile options of the test executables only (the sanitizer build uses -O0: test code compiles 2x faster)")
set(RECAL_SHARED_DATA_DEFAULT "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Where tests look for the shared real datasets unless RECAL_SHARED_DATA is set")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(RecalTargets)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs imgproc features2d flann video calib3d)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
pkg_check_modules(JPEG REQUIRED IMPORTED_TARGET libjpeg)

recal_apply_sanitizers()

# The Python module (python/): on when Debian's python3 and pybind11 are found. The interpreter is /usr/bin/python3
# unless Python3_EXECUTABLE names another: a version manager's python3 first on PATH (pyenv) lacks Debian's numpy,
# pybind11 and open3d. Off by default under sanitizers: their runtime cannot be preloaded into the interpreter.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the module is built for")
endif()
find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
set(_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND AND NOT RECAL_SANITIZE)
  set(_python_default ON)
endif()
option(RECAL_BUILD_PYTHON "Build the Python module (needs python3-dev and pybind11-dev)" ${_python_default})
if(RECAL_BUILD_PYTHON AND NOT (Python3_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "RECAL_BUILD_PYTHON needs Python 3 with its headers and pybind11 (Debian: python3-dev "
                      "pybind11-dev; scripts/deps.sh installs them); interpreter: ${Python3_EXECUTABLE}")
endif()

add_subdirectory(src)
add_subdirectory(apps)
if(RECAL_BUILD_TESTS OR RECAL_BUILD_BENCH)
  add_subdirectory(tests/support)
endif()

if(RECAL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(RECAL_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(RECAL_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(RECAL_BUILD_PYTHON)
  add_subdirectory(python)
endif()
