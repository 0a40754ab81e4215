# The aquavis library: the device layer and its three backends, all in one binary, chosen at run time.
file(GLOB AQUAVIS_HOST_SOURCES CONFIGURE_DEPENDS
  src/core/device_registry.cpp src/core/detector.cpp src/core/enhancer.cpp src/core/region_records.cpp src/core/pipeline.cpp src/core/guidance.cpp src/core/config.cpp src/ops/*.cpp src/track/*.cpp src/scene/*.cpp src/eval/*.cpp src/cpu/*.cpp src/vulkan/*.cpp src/opencl/*.cpp src/io/*.cpp)
add_library(aquavis ${AQUAVIS_HOST_SOURCES})
add_library(aquavis::aquavis ALIAS aquavis)
target_include_directories(aquavis PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(aquavis
  PUBLIC aquavis::types aquavis::reference
  PRIVATE aquavis::kernels aquavis::kernel_constants aquavis::warnings
          Vulkan::Vulkan OpenCL::OpenCL TBB::tbb Eigen3::Eigen yaml-cpp spdlog::spdlog fmt::fmt ${OpenCV_LIBS} Threads::Threads)
target_compile_definitions(aquavis PRIVATE CL_TARGET_OPENCL_VERSION=120)
# The CPU path's hot loops: -O3 lets GCC vectorise the column passes (measured: see docs/benchmarks.md).
set_source_files_properties(src/cpu/cpu_msrcr.cpp PROPERTIES COMPILE_OPTIONS "-O3")
