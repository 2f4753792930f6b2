recal_add_library(features DEPS recal::core recal::geometry recal::registration opencv_core opencv_imgproc opencv_features2d opencv_flann opencv_video opencv_calib3d PRIVATE_DEPS OpenMP::OpenMP_CXX)
