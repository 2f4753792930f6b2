recal_add_library(lab INTERNAL DEPS recal::core recal::io recal::geometry recal::search recal::registration recal::features recal::pipeline recal::sim opencv_core
                  PRIVATE_DEPS opencv_imgproc OpenMP::OpenMP_CXX)
target_include_directories(recal_lab PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../include>")
