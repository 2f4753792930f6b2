recal_add_library(registration DEPS recal::core recal::search recal::geometry PRIVATE_DEPS OpenMP::OpenMP_CXX)
