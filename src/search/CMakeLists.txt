recal_add_library(search DEPS recal::core nanoflann::nanoflann PRIVATE_DEPS OpenMP::OpenMP_CXX)
