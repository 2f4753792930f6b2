recal_add_library(registration DEPS recal::core recal::search recal::geometry PRIVATE_DEPS OpenMP::OpenMP_CXX)
# The point-to-plane kernels select between computed values instead of branching, and the robust kernels' batch
# loops (Tukey's w = 0 beyond c, Huber's c / |r|) are selects too once if-converted; without this flag GCC keeps the
# branches (a select could hide a floating-point trap) and these loops do not vectorise. recal never enables FP
# traps, and the flag allows no reassociation, so results are unchanged.
set_source_files_properties(projective_kernel.cpp robust_kernel.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
# The point-to-plane kernel hands eight-double vectors to the robust weight formulas (robust_weights.hpp); GCC notes
# that passing such a vector changed ABI between versions, which cannot matter here: the formulas are always
# inlined and never called across a library boundary.
set_source_files_properties(point_to_plane_kernel.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-Wno-psabi")
