recal_add_library(io DEPS recal::core nlohmann_json::nlohmann_json PRIVATE_DEPS opencv_core PkgConfig::RECAL_JPEG PkgConfig::RECAL_PNG)
# FFmpeg is loaded on the first Azure Kinect import (ffmpeg_library.cpp): its headers at build time, no library on
# the link line of recal_io or of anything that links it. dlopen is in libc from glibc 2.34 (${CMAKE_DL_LIBS} is
# libdl before that).
target_include_directories(recal_io SYSTEM PRIVATE ${RECAL_LIBAV_INCLUDE_DIRS})
target_compile_options(recal_io PRIVATE ${RECAL_LIBAV_CFLAGS_OTHER})
target_link_libraries(recal_io PRIVATE ${CMAKE_DL_LIBS})
