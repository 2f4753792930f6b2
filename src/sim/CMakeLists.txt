recal_add_library(sim DEPS recal::core recal::io nlohmann_json::nlohmann_json PRIVATE_DEPS OpenMP::OpenMP_CXX)
