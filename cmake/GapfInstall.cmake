# Install rules and packaging (README "Install"), included by the top level after the modules.
#   cmake --install build --prefix P   -> P/bin/gapf, P/share/gapf/{models,class-maps}, and for
#                                         find_package(gapf): P/include/gapf/..., P/lib/libgapf_*.a,
#                                         P/lib/cmake/gapf/gapfConfig.cmake
#   cd build && cpack -G DEB           -> gapf_<version>_<arch>.deb (the executable and its data,
#                                         under /usr) and gapf-dev_<version>_<arch>.deb (libraries,
#                                         headers, CMake package)
# Components: "runtime" (bin, share) and "dev" (lib, include, cmake).
include(CMakePackageConfigHelpers)

set(GAPF_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gapf)
install(EXPORT gapfTargets NAMESPACE gapf:: DESTINATION ${GAPF_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/gapfConfig.cmake.in
  ${PROJECT_BINARY_DIR}/gapfConfig.cmake INSTALL_DESTINATION ${GAPF_CMAKE_DIR})
# 0.x: a minor version may break the API, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/gapfConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/gapfConfig.cmake ${PROJECT_BINARY_DIR}/gapfConfigVersion.cmake
        DESTINATION ${GAPF_CMAKE_DIR} COMPONENT dev)

# The bundled detector and the class maps: <prefix>/share/gapf, where `gapf run` and `gapf detect`
# find the default model (pipeline/src/resources.cpp).
install(FILES ${PROJECT_SOURCE_DIR}/models/gapf-yolov8n.onnx ${PROJECT_SOURCE_DIR}/models/gapf-yolov8n-320.onnx
              ${PROJECT_SOURCE_DIR}/models/gapf-real-csp.onnx
              ${PROJECT_SOURCE_DIR}/models/names.txt
        DESTINATION ${CMAKE_INSTALL_DATADIR}/gapf/models COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/detect/class-maps/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gapf/class-maps
        COMPONENT runtime FILES_MATCHING PATTERN "*.json")
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/THIRD-PARTY-NOTICES.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)

# CPack: Debian packages.
set(CPACK_PACKAGE_NAME gapf)
set(CPACK_PACKAGE_VENDOR "gapf")
set(CPACK_PACKAGE_CONTACT "gapf maintainers <gapf@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Aerial drone frames to a safe UAV flight path (YOLOv8 detection, 3D obstacle map, G-APF planner)")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME gapf)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME gapf-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
# The runtime package's Depends come from the executable's shared libraries (dpkg-shlibdeps,
# package dpkg-dev; CPack also needs `file`); without them, the Debian 12 packages that hold the
# libraries the executable links directly (ldd build/pipeline/gapf, dpkg -S).
find_program(GAPF_DPKG_SHLIBDEPS dpkg-shlibdeps)
find_program(GAPF_FILE_PROGRAM file)
if(GAPF_DPKG_SHLIBDEPS AND GAPF_FILE_PROGRAM)
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
else()
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS
    "libopencv-core406, libopencv-imgproc406, libopencv-imgcodecs406, libopencv-videoio406, libopencv-dnn406, libopencv-calib3d406, liboctomap1.9, libdynamicedt3d1.9, libgeographiclib23, libexiv2-27, libgdal32, libprotobuf32, libonnx1, libspdlog1.10, libfmt9, libstdc++6")
endif()
# gapf-dev: the static libraries' headers and link dependencies (gapfConfig.cmake finds them).
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
  "libeigen3-dev, libspdlog-dev, nlohmann-json3-dev, libnanoflann-dev, liboctomap-dev, libdynamicedt3d-dev, libopencv-dev, libprotobuf-dev, libonnx-dev, libgeographiclib-dev, libexiv2-dev, libgdal-dev")
include(CPack)
