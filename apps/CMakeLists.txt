add_subdirectory(recal)
