# `cmake --install BUILD --prefix P`: the executable, the library with its public headers, the
# data (colour maps) and a CMake package, so that an outside project can
#   find_package(boldray CONFIG REQUIRED)  and link  boldray::boldray.
# `cpack -G DEB` in the build folder makes a Debian package of the same.
include(CMakePackageConfigHelpers)

install(TARGETS boldray RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS boldray_library EXPORT boldrayTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/boldray DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/boldray)

set(boldray_package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/boldray)
install(EXPORT boldrayTargets NAMESPACE boldray:: DESTINATION ${boldray_package_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/boldrayConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/boldrayConfig.cmake
                              INSTALL_DESTINATION ${boldray_package_dir})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/boldrayConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/boldrayConfig.cmake ${CMAKE_BINARY_DIR}/boldrayConfigVersion.cmake
        DESTINATION ${boldray_package_dir})

set(CPACK_PACKAGE_NAME boldray)
set(CPACK_PACKAGE_VENDOR "boldray")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Volume ray casting of structural and functional MRI (NIfTI), in real time")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "boldray developers")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# The run-time libraries of the packages scripts/install-deps.sh builds against (Debian 12).
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libtbb12, libhwy1, libdeflate0, libpng16-16, zlib1g, libglfw3, libgl1, libopengl0, libegl1, libcairo2, fonts-dejavu-core, libstdc++6")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "ffmpeg, mricron-data")
include(CPack)
