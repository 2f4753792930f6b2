recal_add_library(pipeline DEPS recal::core recal::io recal::geometry recal::registration recal::features PRIVATE_DEPS nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
