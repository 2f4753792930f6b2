# recal-peers: PCL and Open3D registration next to recal's on the same clouds (docs/PEERS.md), and
# recal-generalization-pcl: PCL on the cases `recal experiment generalization --export-cases` writes. Built only with
# -DRECAL_BUILD_PEERS=ON; ./scripts/bench-peers.sh installs the Debian packages and builds both.
#
# PCL: only the components registration needs, and no VTK. Even these pull PCL's optional VTK dependency (features
# -> 2d), and Debian 12's VTK config then fails to generate unless MPI (libopenmpi-dev) is found. Nothing here
# draws with VTK, so it is not looked for at all.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search filters features registration)
# Open3D (Debian: libopen3d-dev) installs a CMake package config, Open3D::Open3D, which brings Eigen3 and fmt.
find_package(Open3D REQUIRED CONFIG)
# Open3D parallelises with TBB as well as OpenMP; the program limits both to one thread.
find_package(TBB REQUIRED CONFIG)

set(_generalization_sources generalization_pcl.cpp pcl_multi_scale.cpp)
file(GLOB _peer_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(FILTER _peer_sources EXCLUDE REGEX "/(generalization_pcl|pcl_multi_scale)\\.cpp$")
add_executable(recal-peers ${_peer_sources})
target_include_directories(recal-peers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(recal-peers PRIVATE ${PCL_DEFINITIONS}
                           RECAL_SHARED_DATA_DEFAULT="${RECAL_SHARED_DATA_DEFAULT}")
target_link_libraries(recal-peers PRIVATE recal::core recal::io recal::geometry recal::registration recal::sim
                      ${PCL_LIBRARIES} Open3D::Open3D TBB::tbb CLI11::CLI11 OpenMP::OpenMP_CXX)
recal_target_warnings(recal-peers)
# PCL's templates, instantiated here, trip GCC 12's flow warnings inside Eigen (false positives in system headers).
set_source_files_properties(pcl_methods.cpp pcl_multi_scale.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized;-Wno-array-bounds")

# PCL only (no Open3D): reads the exported PLY files with recal's reader and times with recal-peers' CallTimer.
add_executable(recal-generalization-pcl ${_generalization_sources} call_timer.cpp)
target_include_directories(recal-generalization-pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(recal-generalization-pcl PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(recal-generalization-pcl PRIVATE recal::core recal::io ${PCL_LIBRARIES} CLI11::CLI11
                      nlohmann_json::nlohmann_json)
recal_target_warnings(recal-generalization-pcl)
