recal_add_library(sim DEPS recal::core recal::io PRIVATE_DEPS nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
