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
# The CLI's shared libraries (OpenCV, FFmpeg, libjpeg, libpng, libgomp) from dpkg-shlibdeps; the static libraries and the
# headers need the -dev packages of what the components link and include (the same packages scripts/deps.sh
# installs to build), and pkg-config for the io component's FFmpeg, libjpeg and libpng.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libeigen3-dev, libnanoflann-dev, nlohmann-json3-dev, libopencv-dev, libavformat-dev, libavcodec-dev, libavutil-dev, libjpeg-dev, libpng-dev, pkg-config")
include(CPack)
