# Shared test helpers (real-data lookup, temporary directories, small fixtures).
add_library(recal_test_support STATIC support/test_data.cpp)
target_include_directories(recal_test_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(recal_test_support PUBLIC recal::core recal_box_scenes GTest::gtest)
target_compile_definitions(recal_test_support PRIVATE
                           RECAL_SHARED_DATA_DEFAULT="${RECAL_SHARED_DATA_DEFAULT}"
                           RECAL_CLI_PATH="$<TARGET_FILE:recal>")
recal_target_warnings(recal_test_support)

# One executable per area, in dependency order.
recal_add_test_suite(core DEPS recal::core)
recal_add_test_suite(search DEPS recal::search)
recal_add_test_suite(geometry DEPS recal::geometry recal::io)
recal_add_test_suite(registration DEPS recal::registration recal::io)
recal_add_test_suite(io DEPS recal::io)
recal_add_test_suite(features DEPS recal::features recal::io recal::sim opencv_imgcodecs)
recal_add_test_suite(sim DEPS recal::sim recal::io recal::geometry opencv_core opencv_features2d)
if(TARGET test_sim)
  add_dependencies(test_sim recal)  # simulate_cli_test runs the CLI
endif()
# The saved-model test compares the keypoint frames (OpenCV types) of a model read back with a built one.
recal_add_test_suite(pipeline DEPS recal::pipeline recal::sim recal::io recal::features opencv_core)
if(TARGET test_pipeline)
  # verdict_advice_test reads docs/USER_GUIDE.md, which must give the next steps the library prints.
  target_compile_definitions(test_pipeline PRIVATE RECAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# The study's experiments and the generalization corpus in quick mode: under the sanitizers on a loaded 2-core
# machine they take 7-8 minutes.
recal_add_test_suite(experiments DEPS recal::lab recal::io opencv_imgcodecs TIMEOUT 1200)
recal_add_test_suite(cli DEPS recal::io recal::pipeline nlohmann_json::nlohmann_json)
# Bad input through the CLI, concurrent use of shared objects (docs/RELIABILITY.md).
# The fixtures write YAML calibrations and JPEGs with OpenCV themselves (the pipeline no longer brings it).
recal_add_test_suite(reliability DEPS recal::io recal::geometry recal::search recal::registration recal::pipeline
                     recal::sim nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
if(TARGET test_cli)
  # cli_defaults_test compares the CLI's option structs with the library's settings: the sources that turn flags
  # into settings are compiled in.
  target_sources(test_cli PRIVATE "${PROJECT_SOURCE_DIR}/apps/recal/pipeline_options.cpp"
                 "${PROJECT_SOURCE_DIR}/apps/recal/cell_checks.cpp" "${PROJECT_SOURCE_DIR}/apps/recal/text_format.cpp")
  target_include_directories(test_cli PRIVATE "${PROJECT_SOURCE_DIR}/apps/recal")
  target_link_libraries(test_cli PRIVATE recal::features recal::geometry recal::registration CLI11::CLI11 opencv_core)
endif()
foreach(_suite cli experiments reliability)
  if(TARGET test_${_suite})
    add_dependencies(test_${_suite} recal)
  endif()
endforeach()

# The pipeline's public headers compile with recal's include tree, Eigen and nlohmann_json alone (issue 19: an
# integrator needs no OpenCV include path to use recalibrate and the monitor). One translation unit per header, so
# each includes what it uses; an opencv2/core.hpp that stops the build stands first in the include path, so the
# check also holds where OpenCV's headers sit in a default include directory.
if(TARGET recal_pipeline)
  set(_check_dir "${CMAKE_CURRENT_BINARY_DIR}/pipeline_headers_without_opencv")
  file(CONFIGURE OUTPUT "${_check_dir}/poison/opencv2/core.hpp"
       CONTENT "#error \"a public recal/pipeline header includes OpenCV\"\n")
  file(GLOB _pipeline_headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/include/recal/pipeline/*.hpp")
  set(_header_units "")
  foreach(_header IN LISTS _pipeline_headers)
    get_filename_component(_name "${_header}" NAME)
    file(CONFIGURE OUTPUT "${_check_dir}/${_name}.cpp" CONTENT "#include \"recal/pipeline/${_name}\"\n")
    list(APPEND _header_units "${_check_dir}/${_name}.cpp")
  endforeach()
  add_library(recal_pipeline_headers_without_opencv OBJECT ${_header_units})
  target_include_directories(recal_pipeline_headers_without_opencv BEFORE PRIVATE "${_check_dir}/poison"
                             "${PROJECT_SOURCE_DIR}/include")
  target_link_libraries(recal_pipeline_headers_without_opencv PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
  recal_target_warnings(recal_pipeline_headers_without_opencv)
  # Built with the pipeline's tests, so a header that brings OpenCV back fails the build that runs them.
  if(TARGET test_pipeline)
    add_dependencies(test_pipeline recal_pipeline_headers_without_opencv)
  endif()
endif()
