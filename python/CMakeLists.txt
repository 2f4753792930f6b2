# The Python module: recal._recal (pybind11) and the pure-Python files of the `recal` package, assembled in
# <build>/python/recal so that PYTHONPATH=<build>/python imports it from the build tree (the tests do);
# setup.py builds this target and packs that folder into a wheel.
set(RECAL_PYTHON_PACKAGE_DIR "${CMAKE_CURRENT_BINARY_DIR}/recal")

file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
# NO_EXTRAS: no link-time optimisation of the module's own files (minutes of linking on two cores for nothing: the
# work is in the libraries); Release flags come from the project.
pybind11_add_module(recal_python MODULE NO_EXTRAS ${_sources})
set_target_properties(recal_python PROPERTIES OUTPUT_NAME _recal LIBRARY_OUTPUT_DIRECTORY "${RECAL_PYTHON_PACKAGE_DIR}")
target_link_libraries(recal_python PRIVATE recal::core recal::io recal::geometry recal::registration recal::features
                                           recal::sim recal::pipeline nlohmann_json::nlohmann_json)
# The static libraries' symbols stay inside the module: another extension in the same interpreter (Open3D, which
# has its own nanoflann and Eigen instantiations) can neither bind to them nor replace them.
target_link_options(recal_python PRIVATE -Wl,--exclude-libs,ALL)
recal_target_warnings(recal_python)

foreach(_file __init__.py __init__.pyi py.typed)
  configure_file("${CMAKE_CURRENT_SOURCE_DIR}/recal/${_file}" "${RECAL_PYTHON_PACKAGE_DIR}/${_file}" COPYONLY)
endforeach()

# The Python tests (tests/python, pytest): one ctest entry per file, so that ctest -j runs them side by side. They
# import the module from this build tree and run the recal executable (the CLI's output formats, the same results).
if(RECAL_BUILD_TESTS)
  file(GLOB _tests CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/python/test_*.py")
  foreach(_test ${_tests})
    get_filename_component(_name "${_test}" NAME_WE)
    string(REGEX REPLACE "^test_" "python_" _name "${_name}")
    # No .pytest_cache nor __pycache__ written into the source tree.
    add_test(NAME ${_name} COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${_test}")
    set(_environment "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "RECAL_CLI=$<TARGET_FILE:recal>"
                     "RECAL_SHARED_DATA_DEFAULT=${RECAL_SHARED_DATA_DEFAULT}" "PYTHONDONTWRITEBYTECODE=1")
    set_tests_properties(${_name} PROPERTIES LABELS python TIMEOUT 600 ENVIRONMENT "${_environment}")
  endforeach()
endif()
