# Installs the library, its headers, the command, and an exported CMake package: find_package(aquavis).
include(CMakePackageConfigHelpers)
set(AQUAVIS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/aquavis)

install(TARGETS aquavis aquavis_device aquavis_pipeline aquavis_io aquavis_types aquavis_reference aquavis_kernels
                aquavis_kernel_constants aquavis_warnings aquavis_numerics
        EXPORT aquavisTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS aquavis_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY host/include/aquavis reference/include/aquavis DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The constants the reference headers share with the kernels (background_constants.h, fct_constants.h, ...).
install(DIRECTORY kernels/common/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/aquavis/kernels FILES_MATCHING PATTERN "*.h")
# The exported config looks for what this build linked, no more: a CPU-only build needs no Vulkan or OpenCL.
set(AQUAVIS_CONFIG_DEPENDENCIES "")
if(AQUAVIS_WITH_VULKAN)
  string(APPEND AQUAVIS_CONFIG_DEPENDENCIES "find_dependency(Vulkan)\n")
endif()
if(AQUAVIS_WITH_OPENCL)
  string(APPEND AQUAVIS_CONFIG_DEPENDENCIES "find_dependency(OpenCL)\n")
endif()
set(_aquavis_opencv_components core imgproc imgcodecs calib3d ${AQUAVIS_OPENCV_OPTION_COMPONENTS})
list(JOIN _aquavis_opencv_components " " _aquavis_opencv_components)
string(APPEND AQUAVIS_CONFIG_DEPENDENCIES "find_dependency(OpenCV COMPONENTS ${_aquavis_opencv_components})\n")
install(EXPORT aquavisTargets NAMESPACE aquavis:: DESTINATION ${AQUAVIS_CMAKE_DIR})
configure_package_config_file(cmake/aquavisConfig.cmake.in ${PROJECT_BINARY_DIR}/aquavisConfig.cmake
                              INSTALL_DESTINATION ${AQUAVIS_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/aquavisConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/aquavisConfig.cmake ${PROJECT_BINARY_DIR}/aquavisConfigVersion.cmake
        DESTINATION ${AQUAVIS_CMAKE_DIR})
