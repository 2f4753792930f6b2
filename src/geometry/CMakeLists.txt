recal_add_library(geometry DEPS recal::core recal::search PRIVATE_DEPS OpenMP::OpenMP_CXX)
