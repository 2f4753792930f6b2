# recal::features (and OpenCV behind it) is private: the public headers name only its OpenCV-free options
# (features/keypoint_options.hpp); the static library still brings it to the consumer's link.
recal_add_library(pipeline DEPS recal::core recal::io recal::geometry recal::registration nlohmann_json::nlohmann_json
                  PRIVATE_DEPS recal::features OpenMP::OpenMP_CXX)
# The depth comparison's vector loop is compiled per ISA (AVX2 clones have FMA); without contraction every clone
# rounds as the plain per-point code does, so its counts are the same bits on every CPU (depth_consistency.cpp).
set_source_files_properties(depth_consistency.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
