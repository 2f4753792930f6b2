# Dependency order: the core areas (core, search, geometry, registration) use Eigen and nanoflann only;
# OpenCV enters at io and features.
add_subdirectory(core)
add_subdirectory(search)
add_subdirectory(geometry)
add_subdirectory(registration)
if(RECAL_REGISTRATION_ONLY)
  return()
endif()
add_subdirectory(io)
add_subdirectory(features)
add_subdirectory(sim)
add_subdirectory(pipeline)
