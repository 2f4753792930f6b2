recal_add_library(registration DEPS recal::core recal::search recal::geometry PRIVATE_DEPS OpenMP::OpenMP_CXX)
# The point-to-plane kernel selects between computed values instead of branching; without this flag GCC keeps the
# branches (a select could hide a floating-point trap) and the lane loop does not vectorise. recal never enables FP
# traps, and the flag allows no reassociation, so results are unchanged.
set_source_files_properties(point_to_plane_kernel.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
set_source_files_properties(projective_kernel.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
