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
recal_add_test_suite(features DEPS recal::features recal::io recal::sim)
recal_add_test_suite(sim DEPS recal::sim recal::io recal::geometry opencv_core opencv_features2d)
if(TARGET test_sim)
  add_dependencies(test_sim recal)  # simulate_cli_test runs the CLI
endif()
recal_add_test_suite(pipeline DEPS recal::pipeline recal::sim recal::io)
if(TARGET test_pipeline)
  # verdict_advice_test reads docs/USER_GUIDE.md, which must give the next steps the library prints.
  target_compile_definitions(test_pipeline PRIVATE RECAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# The study's experiments and the generalization corpus in quick mode: under the sanitizers on a loaded 2-core
# machine they take 7-8 minutes.
recal_add_test_suite(experiments DEPS recal::experiments recal::io opencv_imgcodecs TIMEOUT 1200)
recal_add_test_suite(cli DEPS recal::io recal::pipeline nlohmann_json::nlohmann_json)
# Bad input through the CLI, concurrent use of shared objects (docs/RELIABILITY.md).
recal_add_test_suite(reliability DEPS recal::io recal::geometry recal::search recal::registration recal::pipeline
                     recal::sim nlohmann_json::nlohmann_json)
foreach(_suite cli experiments reliability)
  if(TARGET test_${_suite})
    add_dependencies(test_${_suite} recal)
  endif()
endforeach()
