recal_add_library(io DEPS recal::core nlohmann_json::nlohmann_json PRIVATE_DEPS opencv_core PkgConfig::RECAL_LIBAV PkgConfig::RECAL_JPEG PkgConfig::RECAL_PNG)
