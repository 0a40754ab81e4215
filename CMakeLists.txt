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
include(AquavisEmbed)

# Every dependency is a Debian 12 package; nothing is downloaded.
find_package(Vulkan 1.2 REQUIRED COMPONENTS glslangValidator)
find_program(AQUAVIS_SPIRV_VAL spirv-val REQUIRED)
find_package(OpenCL 1.2 REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio video bgsegm tracking dnn)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(TBB REQUIRED)  # oneTBB: the CPU backend's threads
find_package(Threads REQUIRED)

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

include(AquavisInstall)
