# recal-peers: PCL and Open3D registration next to recal's on the same clouds (docs/PEERS.md). Built only with
# -DRECAL_BUILD_PEERS=ON; ./scripts/bench-peers.sh installs the Debian packages, builds and runs it.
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

file(GLOB _peer_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(recal-peers ${_peer_sources})
target_include_directories(recal-peers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(recal-peers PRIVATE ${PCL_DEFINITIONS}
                           RECAL_SHARED_DATA_DEFAULT="${RECAL_SHARED_DATA_DEFAULT}")
target_link_libraries(recal-peers PRIVATE recal::core recal::io recal::geometry recal::registration recal::sim
                      ${PCL_LIBRARIES} Open3D::Open3D TBB::tbb CLI11::CLI11 OpenMP::OpenMP_CXX)
recal_target_warnings(recal-peers)
# PCL's templates, instantiated here, trip GCC 12's flow warnings inside Eigen (false positives in system headers).
set_source_files_properties(pcl_methods.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized;-Wno-array-bounds")
