# The installed package: one component per product area (recal::core, recal::registration, recal::pipeline, ...),
# each with its own export set, so that find_package(recal COMPONENTS registration) loads and finds only what
# registration needs. What an area needs is read from the DEPS of recal_add_library, never listed a second time.
#
# Third-party packages are named by a key. For each key the top-level CMakeLists.txt sets how it is found, and the
# installed config repeats exactly that:
#   RECAL_FIND_<key>        find_package arguments (without REQUIRED)
#   RECAL_PKGCONFIG_<key>   or: pkg-config modules, imported as PkgConfig::RECAL_<KEY>
#   RECAL_PC_<key>          what recal-<area>.pc puts in Requires (or, for OpenMP, in Libs)

include(CMakePackageConfigHelpers)
set(RECAL_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/recal")

# The package key behind a link item of recal_add_library.
function(_recal_package_key item out)
  if(item MATCHES "^Eigen3::")
    set(_key Eigen3)
  elseif(item MATCHES "^nanoflann::")
    set(_key nanoflann)
  elseif(item MATCHES "^opencv_")
    set(_key OpenCV)
  elseif(item MATCHES "^nlohmann_json::")
    set(_key nlohmann_json)
  elseif(item MATCHES "^OpenMP::")
    set(_key OpenMP)
  elseif(item MATCHES "^PkgConfig::RECAL_(.+)$")
    string(TOLOWER "${CMAKE_MATCH_1}" _key)
  else()
    message(FATAL_ERROR "recal: no package key for link item '${item}': add it to cmake/RecalPackage.cmake")
  endif()
  set(${out} ${_key} PARENT_SCOPE)
endfunction()

# Called by recal_add_library for every area that is part of the product. Records the area's closure of recal areas
# (dependency order, the area last) and of package keys, and installs its library and headers.
function(recal_register_component area)
  cmake_parse_arguments(ARG "" "" "DEPS;UNINSTALLED_HEADERS" ${ARGN})
  set(_needs "")
  set(_packages "")
  foreach(_item IN LISTS ARG_DEPS)
    if(_item MATCHES "^recal::(.+)$")
      get_property(_dep_needs GLOBAL PROPERTY RECAL_NEEDS_${CMAKE_MATCH_1})
      get_property(_dep_packages GLOBAL PROPERTY RECAL_PACKAGES_${CMAKE_MATCH_1})
      if(NOT _dep_needs)
        message(FATAL_ERROR "recal: area ${area} needs ${_item}, which is internal or not added before it")
      endif()
      list(APPEND _needs ${_dep_needs})
      list(APPEND _packages ${_dep_packages})
    else()
      _recal_package_key(${_item} _key)
      list(APPEND _packages ${_key})
    endif()
  endforeach()
  list(APPEND _needs ${area})
  list(REMOVE_DUPLICATES _needs)
  list(REMOVE_DUPLICATES _packages)
  set_property(GLOBAL PROPERTY RECAL_NEEDS_${area} ${_needs})
  set_property(GLOBAL PROPERTY RECAL_PACKAGES_${area} ${_packages})
  set_property(GLOBAL APPEND PROPERTY RECAL_COMPONENTS ${area})

  if(NOT RECAL_INSTALL)
    return()
  endif()
  install(TARGETS recal_${area} EXPORT recal-${area}-targets ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
  install(EXPORT recal-${area}-targets NAMESPACE recal:: DESTINATION "${RECAL_INSTALL_CMAKEDIR}")
  set(_excludes "")
  foreach(_header IN LISTS ARG_UNINSTALLED_HEADERS)
    list(APPEND _excludes PATTERN "${_header}" EXCLUDE)
  endforeach()
  if(IS_DIRECTORY "${PROJECT_SOURCE_DIR}/include/recal/${area}")
    install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/recal/${area}" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/recal"
            ${_excludes})
  endif()
  # The area's entry header beside its folder (recal/registration.hpp), where it has one.
  if(EXISTS "${PROJECT_SOURCE_DIR}/include/recal/${area}.hpp")
    install(FILES "${PROJECT_SOURCE_DIR}/include/recal/${area}.hpp" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/recal")
  endif()
endfunction()

# recal-<area>.pc for every component and recal.pc for all of them. The libraries are static, so their packages
# are Requires (not Requires.private) and the libraries follow in link order (an area before what it needs).
function(_recal_write_pkgconfig name description areas packages)
  set(_requires "")
  set(_libs "")
  foreach(_key IN LISTS packages)
    if(_key STREQUAL "OpenMP")
      string(APPEND _libs " ${RECAL_PC_OpenMP}")
    else()
      list(APPEND _requires ${RECAL_PC_${_key}})
    endif()
  endforeach()
  list(REVERSE areas)
  set(_archives "")
  foreach(_area IN LISTS areas)
    string(APPEND _archives " -lrecal_${_area}")
  endforeach()
  list(JOIN _requires " " _requires)
  # Relative to the .pc file, so the tree stays right wherever it is installed (cmake --install --prefix, a .deb).
  file(RELATIVE_PATH _up "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
  string(REGEX REPLACE "/$" "" _up "${_up}")
  file(WRITE "${PROJECT_BINARY_DIR}/pkgconfig/${name}.pc"
       "prefix=\${pcfiledir}/${_up}\n"
       "libdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}\n"
       "includedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}\n\n"
       "Name: ${name}\n"
       "Description: ${description}\n"
       "Version: ${PROJECT_VERSION}\n"
       "Requires: ${_requires}\n"
       "Cflags: -I\${includedir}\n"
       "Libs: -L\${libdir}${_archives}${_libs}\n")
  install(FILES "${PROJECT_BINARY_DIR}/pkgconfig/${name}.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
endfunction()

# After every area is added: recal-config.cmake, its version file, the component table and the pkg-config files.
function(recal_install_package)
  get_property(_components GLOBAL PROPERTY RECAL_COMPONENTS)
  set(_table "# Written by cmake/RecalPackage.cmake: each component's recal areas and third-party packages.\n")
  string(APPEND _table "set(_recal_components ${_components})\n")
  set(_all_packages "")
  foreach(_area IN LISTS _components)
    get_property(_needs GLOBAL PROPERTY RECAL_NEEDS_${_area})
    get_property(_packages GLOBAL PROPERTY RECAL_PACKAGES_${_area})
    string(APPEND _table "set(_recal_${_area}_needs ${_needs})\nset(_recal_${_area}_packages ${_packages})\n")
    list(APPEND _all_packages ${_packages})
    _recal_write_pkgconfig(recal-${_area} "recal ${_area} (${PROJECT_DESCRIPTION})" "${_needs}" "${_packages}")
  endforeach()
  list(REMOVE_DUPLICATES _all_packages)
  foreach(_key IN LISTS _all_packages)
    if(DEFINED RECAL_PKGCONFIG_${_key})
      string(APPEND _table "set(_recal_pkgconfig_${_key} ${RECAL_PKGCONFIG_${_key}})\n")
    elseif(DEFINED RECAL_FIND_${_key})
      string(APPEND _table "set(_recal_find_${_key} ${RECAL_FIND_${_key}})\n")
    else()
      message(FATAL_ERROR "recal: package key ${_key} has neither RECAL_FIND_${_key} nor RECAL_PKGCONFIG_${_key}")
    endif()
  endforeach()
  _recal_write_pkgconfig(recal "${PROJECT_DESCRIPTION}" "${_components}" "${_all_packages}")

  file(WRITE "${PROJECT_BINARY_DIR}/cmake/recal-components.cmake" "${_table}")
  configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/recal-config.cmake.in"
                                "${PROJECT_BINARY_DIR}/cmake/recal-config.cmake"
                                INSTALL_DESTINATION "${RECAL_INSTALL_CMAKEDIR}")
  # 0.x: a minor version may change the API.
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/cmake/recal-config-version.cmake"
                                   COMPATIBILITY SameMinorVersion)
  install(FILES "${PROJECT_BINARY_DIR}/cmake/recal-config.cmake" "${PROJECT_BINARY_DIR}/cmake/recal-config-version.cmake"
                "${PROJECT_BINARY_DIR}/cmake/recal-components.cmake"
          DESTINATION "${RECAL_INSTALL_CMAKEDIR}")
endfunction()
