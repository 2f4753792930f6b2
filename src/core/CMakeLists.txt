recal_add_library(core DEPS Eigen3::Eigen)
