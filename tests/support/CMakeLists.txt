# The box scenes that the registration tests and benchmarks ray-cast. A library, not test code: it is compiled with
# the library's optimisation even where the test executables are not (the sanitizer build's -O0).
add_library(recal_box_scenes STATIC box_scenes.cpp)
target_include_directories(recal_box_scenes PUBLIC "${PROJECT_SOURCE_DIR}/tests")
target_link_libraries(recal_box_scenes PUBLIC recal::core)
recal_target_warnings(recal_box_scenes)
