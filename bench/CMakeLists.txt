# Google Benchmark micro-benchmarks: every bench/*.cpp is one executable bench_<name>.
# Run them with ./scripts/bench.sh, which writes CSV into bench/results/. They never gate the tests.
file(GLOB _benches CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(_source ${_benches})
  get_filename_component(_name ${_source} NAME_WE)
  add_executable(bench_${_name} ${_source})
  target_link_libraries(bench_${_name} PRIVATE recal::core recal::io recal::geometry recal::search
                        recal::registration recal::features recal::sim recal::pipeline
                        recal_box_scenes benchmark::benchmark OpenMP::OpenMP_CXX)
  target_compile_definitions(bench_${_name} PRIVATE RECAL_SHARED_DATA_DEFAULT="${RECAL_SHARED_DATA_DEFAULT}")
  recal_target_warnings(bench_${_name})
endforeach()
if(RECAL_BUILD_PEERS)
  add_subdirectory(peers)
endif()
# bench_features runs the study's baseline (study_keypoint_icp) beside recal's coarse stage.
target_link_libraries(bench_features PRIVATE recal::lab opencv_imgcodecs)
