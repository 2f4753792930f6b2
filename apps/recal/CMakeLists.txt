# The CLI: one file per subcommand, all linked into one `recal` executable.
file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(recal ${_sources})
target_link_libraries(recal PRIVATE recal::core recal::io recal::geometry recal::search recal::registration
                                    recal::features recal::sim recal::pipeline recal::lab CLI11::CLI11
                                    nlohmann_json::nlohmann_json)
recal_target_warnings(recal)
if(RECAL_INSTALL)
  install(TARGETS recal RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
endif()
