# One place for warnings, sanitizers and the shape of every recal target.

# Strict warnings for project code only (third-party headers are SYSTEM includes).
function(recal_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wcast-align -Wnull-dereference)
endfunction()

# Sanitizers for every target of the build (RECAL_SANITIZE), and libFuzzer's coverage instrumentation of the library
# when fuzz targets are built. Any stop on a sanitizer finding is an error (no recovery).
function(recal_apply_sanitizers)
  if(RECAL_SANITIZE)
    string(REPLACE ";" "," _list "${RECAL_SANITIZE}")
    add_compile_options(-fsanitize=${_list} -fno-omit-frame-pointer -fno-sanitize-recover=all)
    add_link_options(-fsanitize=${_list})
    # What the tests (and the CLI they start) run with: every finding stops the process with a report and a stack.
    # The exit code 86 tells a sanitizer finding from recal's own codes (0, 1, 2) in the CLI tests.
    set(_env "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:exitcode=86")
    if("address" IN_LIST RECAL_SANITIZE)
      list(APPEND _env "ASAN_OPTIONS=detect_leaks=1:check_initialization_order=1:strict_init_order=1:exitcode=86")
    endif()
    if("thread" IN_LIST RECAL_SANITIZE)
      list(APPEND _env "TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:exitcode=86")
    endif()
    set(RECAL_SANITIZER_ENVIRONMENT "${_env}" PARENT_SCOPE)
  endif()
  if(RECAL_BUILD_FUZZERS)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
      message(FATAL_ERROR "RECAL_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
    endif()
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endfunction()

# recal_add_library(area DEPS ... [PRIVATE_DEPS ...] [INTERNAL] [UNINSTALLED_HEADERS file ...]): every .cpp in
# src/<area>/ becomes recal_<area>, alias recal::<area>. Globbing keeps adding a file to an area a one-file change.
# Unless INTERNAL, the area is a component of the installed package (RecalPackage.cmake): its library, its headers
# but UNINSTALLED_HEADERS, and what it needs of recal and of third-party packages, read from DEPS and PRIVATE_DEPS
# (static libraries: a consumer links the private ones too).
function(recal_add_library area)
  cmake_parse_arguments(ARG "INTERNAL" "" "DEPS;PRIVATE_DEPS;UNINSTALLED_HEADERS" ${ARGN})
  set(_include "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>" "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  if(NOT _sources)
    # An area not written yet: a header-only placeholder keeps the dependency graph whole.
    add_library(recal_${area} INTERFACE)
    target_include_directories(recal_${area} INTERFACE ${_include})
    target_link_libraries(recal_${area} INTERFACE ${ARG_DEPS})
  else()
    add_library(recal_${area} STATIC ${_sources})
    target_include_directories(recal_${area} PUBLIC ${_include})
    target_link_libraries(recal_${area} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    set_target_properties(recal_${area} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    # Position-independent code in GCC otherwise assumes any exported function may be replaced at load time and
    # will not inline it across the file (a robust kernel's per-pair weight() stayed a call); these are static
    # libraries linked into executables, where nothing is interposed. Clang assumes this already.
    target_compile_options(recal_${area} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)
    recal_target_warnings(recal_${area})
  endif()
  add_library(recal::${area} ALIAS recal_${area})
  # Installed as recal::<area>, the same name as inside the tree.
  set_target_properties(recal_${area} PROPERTIES EXPORT_NAME ${area})
  if(NOT ARG_INTERNAL)
    recal_register_component(${area} DEPS ${ARG_DEPS} ${ARG_PRIVATE_DEPS} UNINSTALLED_HEADERS ${ARG_UNINSTALLED_HEADERS})
  endif()
endfunction()

# recal_add_test_suite(area DEPS ...): every .cpp in tests/<area>/ becomes one executable test_<area>.
function(recal_add_test_suite area)
  cmake_parse_arguments(ARG "" "TIMEOUT" "DEPS" ${ARGN})
  file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp")
  if(NOT _sources)
    return()
  endif()
  add_executable(test_${area} ${_sources})
  target_link_libraries(test_${area} PRIVATE recal_test_support ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_options(test_${area} PRIVATE ${RECAL_TEST_COMPILE_OPTIONS})
  recal_target_warnings(test_${area})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  add_test(NAME ${area} COMMAND test_${area} --gtest_brief=1)
  set(_environment "RECAL_TEST_BINARY_DIR=${CMAKE_BINARY_DIR}" ${RECAL_SANITIZER_ENVIRONMENT})
  set_tests_properties(${area} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS ${area} ENVIRONMENT "${_environment}")
endfunction()
