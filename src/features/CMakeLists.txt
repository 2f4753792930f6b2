# study_keypoint_icp is the study's baseline, compiled for `recal experiment`: not library API.
recal_add_library(features DEPS recal::core recal::geometry recal::registration opencv_core opencv_imgproc opencv_features2d opencv_imgcodecs opencv_flann opencv_video opencv_calib3d PRIVATE_DEPS OpenMP::OpenMP_CXX
                  UNINSTALLED_HEADERS study_keypoint_icp.hpp)
