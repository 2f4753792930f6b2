# libFuzzer targets, one per reader (scripts/fuzz.sh builds and runs them). Needs clang: configure with
# -DCMAKE_CXX_COMPILER=clang++ -DRECAL_BUILD_FUZZERS=ON -DRECAL_SANITIZE="address;undefined"; the library is then
# built with coverage instrumentation (-fsanitize=fuzzer-no-link, see cmake/RecalTargets.cmake).
add_library(recal_fuzz_support STATIC fuzz_target.cpp)
target_link_libraries(recal_fuzz_support PUBLIC recal::core)
recal_target_warnings(recal_fuzz_support)

# recal_add_fuzzer(name DEPS ...): fuzz/<name>_fuzzer.cpp becomes the executable fuzz_<name>.
function(recal_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(fuzz_${name} ${name}_fuzzer.cpp)
  target_link_libraries(fuzz_${name} PRIVATE recal_fuzz_support ${ARG_DEPS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  recal_target_warnings(fuzz_${name})
endfunction()

recal_add_fuzzer(pcd DEPS recal::io)
recal_add_fuzzer(ply DEPS recal::io)
recal_add_fuzzer(calibration_json DEPS recal::io)
recal_add_fuzzer(ground_truth_json DEPS recal::io)
recal_add_fuzzer(intrinsics_yaml DEPS recal::io ${OpenCV_LIBS})
recal_add_fuzzer(recording_png DEPS recal::io ${OpenCV_LIBS})
recal_add_fuzzer(azure_mkv DEPS recal::io PkgConfig::RECAL_LIBAV)
recal_add_fuzzer(scene_json DEPS recal::sim)
