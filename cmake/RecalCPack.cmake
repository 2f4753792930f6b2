# `cpack -G DEB` in the build folder: one package with the CLI and the development files (headers, static libraries,
# CMake package, pkg-config files), installed under /usr.
set(CPACK_PACKAGE_NAME recal)
set(CPACK_PACKAGE_VENDOR "recal")
set(CPACK_PACKAGE_CONTACT "recal maintainers <recal@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}: CLI and C++ library")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# The CLI's shared libraries (OpenCV, libjpeg, libpng, libgomp) from dpkg-shlibdeps; the static libraries and the
# headers need the -dev packages of what the components link and include, and pkg-config for the io component's
# libjpeg and libpng. FFmpeg is neither linked nor included by what is installed: the io component loads libavformat
# (of the major version recal was built with) when `recal convert` or import_dataset first reads an Azure Kinect
# .mkv, so dpkg-shlibdeps cannot see it and it is recommended here; without it that import fails with a message
# naming the package, and everything else works.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libeigen3-dev, libnanoflann-dev, nlohmann-json3-dev, libopencv-dev, libjpeg-dev, libpng-dev, pkg-config")
string(REGEX MATCH "^[0-9]+" _recal_avformat_major "${RECAL_LIBAV_libavformat_VERSION}")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libavformat${_recal_avformat_major}")
include(CPack)
