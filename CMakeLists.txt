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

include(CMakeDependentOption)
# Only the core areas (core, search, geometry, registration): Eigen and nanoflann are all they need, for a project
# that adds recal with add_subdirectory to register clouds. Without io, features and pipeline there is no CLI, no
# examples beyond register_clouds, and no tests or benchmarks (they run the whole product).
option(RECAL_REGISTRATION_ONLY "Build only core, search, geometry and registration (no OpenCV, FFmpeg, libjpeg, libpng)" OFF)
# Tests, benchmarks and the CLI are built only when recal is the top-level project, never inside someone else's;
# the tests and benchmarks run the CLI.
cmake_dependent_option(RECAL_BUILD_CLI "Build the recal command-line tool" ON
                       "PROJECT_IS_TOP_LEVEL;NOT RECAL_REGISTRATION_ONLY" OFF)
cmake_dependent_option(RECAL_BUILD_TESTS "Build the GoogleTest suites" ON "RECAL_BUILD_CLI" OFF)
cmake_dependent_option(RECAL_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON "RECAL_BUILD_CLI" OFF)
option(RECAL_BUILD_EXAMPLES "Build examples/ against the targets of this tree" ${PROJECT_IS_TOP_LEVEL})
option(RECAL_INSTALL "Install the libraries, headers, CLI, CMake package and pkg-config files" ${PROJECT_IS_TOP_LEVEL})
option(RECAL_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(RECAL_BUILD_PEERS "Build bench/peers against PCL and Open3D" OFF)
set(RECAL_SANITIZE "" CACHE STRING "Sanitizers to build with: '', 'address;undefined' or 'thread'")
set(RECAL_TEST_COMPILE_OPTIONS "" CACHE STRING
    "Extra compile options of the test executables only (the sanitizer build uses -O0: test code compiles 2x faster)")
set(RECAL_SHARED_DATA_DEFAULT "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Where tests look for the shared real datasets unless RECAL_SHARED_DATA is set")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(RecalTargets)
include(RecalPackage)

# How each third-party package of the library is found; the installed recal-config.cmake finds them the same way,
# and only those the requested components need (RecalPackage.cmake).
set(RECAL_FIND_Eigen3 Eigen3 3.4 NO_MODULE)
set(RECAL_FIND_nanoflann nanoflann)
set(RECAL_FIND_OpenMP OpenMP COMPONENTS CXX)
set(RECAL_FIND_OpenCV OpenCV 4 COMPONENTS core imgproc features2d flann video calib3d)
set(RECAL_FIND_nlohmann_json nlohmann_json 3)
set(RECAL_PKGCONFIG_jpeg libjpeg)
set(RECAL_PKGCONFIG_png libpng)
set(RECAL_PC_Eigen3 eigen3)
set(RECAL_PC_nanoflann nanoflann)
set(RECAL_PC_OpenMP -fopenmp)
set(RECAL_PC_OpenCV opencv4)
set(RECAL_PC_nlohmann_json nlohmann_json)
set(RECAL_PC_jpeg ${RECAL_PKGCONFIG_jpeg})
set(RECAL_PC_png ${RECAL_PKGCONFIG_png})

find_package(${RECAL_FIND_Eigen3} REQUIRED)
find_package(${RECAL_FIND_nanoflann} REQUIRED)
find_package(${RECAL_FIND_OpenMP} REQUIRED)
if(NOT RECAL_REGISTRATION_ONLY)
  find_package(${RECAL_FIND_OpenCV} REQUIRED)
  find_package(${RECAL_FIND_nlohmann_json} REQUIRED)
  find_package(PkgConfig REQUIRED)
  # FFmpeg's headers only: recal_io loads the libraries when it first reads an Azure Kinect recording, so no
  # component needs them at link time (src/io/CMakeLists.txt). The fuzzer that writes .mkv seeds links them.
  pkg_check_modules(RECAL_LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
  pkg_check_modules(RECAL_JPEG REQUIRED IMPORTED_TARGET ${RECAL_PKGCONFIG_jpeg})
  pkg_check_modules(RECAL_PNG REQUIRED IMPORTED_TARGET ${RECAL_PKGCONFIG_png})
endif()

recal_apply_sanitizers()

# The Python module (python/): on when Debian's python3 and pybind11 are found. The interpreter is /usr/bin/python3
# unless Python3_EXECUTABLE names another: a version manager's python3 first on PATH (pyenv) lacks Debian's numpy,
# pybind11 and open3d. Off by default under sanitizers (their runtime cannot be preloaded into the interpreter) and
# for a registration-only build (the module binds the pipeline too).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the module is built for")
endif()
find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
set(_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND AND NOT RECAL_SANITIZE AND NOT RECAL_REGISTRATION_ONLY)
  set(_python_default ON)
endif()
option(RECAL_BUILD_PYTHON "Build the Python module (needs python3-dev and pybind11-dev)" ${_python_default})
if(RECAL_BUILD_PYTHON AND NOT (Python3_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "RECAL_BUILD_PYTHON needs Python 3 with its headers and pybind11 (Debian: python3-dev "
                      "pybind11-dev; scripts/deps.sh installs them); interpreter: ${Python3_EXECUTABLE}")
endif()

# The product: the library's areas (src/, include/recal/), the CLI (apps/) and the examples.
add_subdirectory(src)
if(RECAL_BUILD_CLI)
  # The research harness (lab/): the study's experiments behind `recal experiment`, never installed.
  add_subdirectory(lab)
  find_package(CLI11 REQUIRED)
  add_subdirectory(apps)
endif()
if(RECAL_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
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

if(RECAL_INSTALL)
  recal_install_package()
  if(PROJECT_IS_TOP_LEVEL)
    include(RecalCPack)
  endif()
endif()
if(RECAL_BUILD_PYTHON)
  add_subdirectory(python)
endif()
