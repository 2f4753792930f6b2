recal_add_library(pipeline DEPS recal::core recal::io recal::geometry recal::registration recal::features nlohmann_json::nlohmann_json PRIVATE_DEPS OpenMP::OpenMP_CXX)
