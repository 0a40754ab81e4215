cmake_minimum_required(VERSION 3.25)
project(aquavis VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Portable vision pipeline for small underwater robots (Vulkan, OpenCL, CPU)")

set(AQUAVIS_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(AQUAVIS_TOP_LEVEL ON)
endif()
option(AQUAVIS_BUILD_TESTS "Build the test suite" ${AQUAVIS_TOP_LEVEL})
option(AQUAVIS_BUILD_EXAMPLES "Build the examples" ${AQUAVIS_TOP_LEVEL})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(AquavisWarnings)
include(AquavisSanitize)
include(AquavisFuzz)
include(AquavisEmbed)

# Optional parts, each ON by default. A part that is ON and whose dependency is missing stops the
# configure with the option and the Debian package to install (cmake/AquavisDependencies.cmake).
option(AQUAVIS_WITH_VULKAN "The Vulkan backend (libvulkan-dev, glslang-tools, spirv-tools)" ON)
option(AQUAVIS_WITH_OPENCL "The OpenCL backend (ocl-icd-opencl-dev, opencl-headers)" ON)
option(AQUAVIS_WITH_VIDEOIO "Video files, cameras and streams through OpenCV videoio (libopencv-videoio-dev)" ON)
option(AQUAVIS_WITH_DNN "ONNX siam backbones through OpenCV dnn (libopencv-dnn-dev)" ON)

# Every dependency is a Debian 12 package; nothing is downloaded.
include(AquavisDependencies)

add_subdirectory(host/src/core)  # plain types used by every layer
add_subdirectory(kernels)
add_subdirectory(reference)
add_subdirectory(host)
add_subdirectory(bench)  # the harness behind `aquavis bench`; always built
add_subdirectory(host/src/cli)
if(AQUAVIS_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(AQUAVIS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The fuzz targets (AQUAVIS_FUZZ), or with tests their corpus replays (ctest -L fuzz).
if(AQUAVIS_FUZZ OR AQUAVIS_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()

include(AquavisInstall)
aquavis_feature_summary()
