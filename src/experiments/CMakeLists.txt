recal_add_library(experiments INTERNAL DEPS recal::core recal::io recal::geometry recal::search recal::registration recal::features recal::pipeline recal::sim opencv_core
                  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs OpenMP::OpenMP_CXX)
