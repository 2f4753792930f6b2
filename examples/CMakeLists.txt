# The library examples. Inside recal's tree they build against its targets (RECAL_BUILD_EXAMPLES); on their own they
# are an outside project against the installed package:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/where/recal/is/installed
# RECAL_EXAMPLES picks which to build, and find_package asks only for the components those need.
cmake_minimum_required(VERSION 3.22)
project(recal_examples LANGUAGES CXX)

set(RECAL_EXAMPLES "register_clouds;recalibrate;monitor" CACHE STRING "Examples to build")
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  if("register_clouds" IN_LIST RECAL_EXAMPLES)
    find_package(recal 0.1 REQUIRED COMPONENTS registration)
  endif()
  if("recalibrate" IN_LIST RECAL_EXAMPLES OR "monitor" IN_LIST RECAL_EXAMPLES)
    find_package(recal 0.1 REQUIRED COMPONENTS io pipeline)
  endif()
endif()

if("register_clouds" IN_LIST RECAL_EXAMPLES)
  add_executable(register_clouds register_clouds.cpp)
  target_link_libraries(register_clouds PRIVATE recal::registration)
endif()
# Inside the tree with RECAL_REGISTRATION_ONLY there is no pipeline.
if(TARGET recal::pipeline)
  foreach(_example recalibrate monitor)
    if(_example IN_LIST RECAL_EXAMPLES)
      add_executable(${_example} ${_example}.cpp)
      target_link_libraries(${_example} PRIVATE recal::io recal::pipeline)
    endif()
  endforeach()
endif()
# Inside the tree, the project's warnings hold for the examples too.
if(COMMAND recal_target_warnings)
  foreach(_example IN LISTS RECAL_EXAMPLES)
    if(TARGET ${_example})
      recal_target_warnings(${_example})
    endif()
  endforeach()
endif()
