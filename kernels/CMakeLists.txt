# Constants shared by C++, GLSL and OpenCL C.
add_library(aquavis_kernel_constants INTERFACE)
add_library(aquavis::kernel_constants ALIAS aquavis_kernel_constants)
target_include_directories(aquavis_kernel_constants INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/common>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/aquavis/kernels>)

# The embedded kernels of the backends that are built: SPIR-V (validated) with AQUAVIS_WITH_VULKAN,
# OpenCL C sources with AQUAVIS_WITH_OPENCL. Part of the device layer (linked by aquavis::device).
set(AQUAVIS_GLSL)
set(AQUAVIS_OPENCL)
if(AQUAVIS_WITH_VULKAN)
  file(GLOB AQUAVIS_GLSL RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS vulkan/*.comp)
endif()
if(AQUAVIS_WITH_OPENCL)
  file(GLOB AQUAVIS_OPENCL RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS opencl/*.cl)
endif()
add_library(aquavis_kernels STATIC)
add_library(aquavis::kernels ALIAS aquavis_kernels)
target_link_libraries(aquavis_kernels PUBLIC aquavis::types)
aquavis_embed_kernels(TARGET aquavis_kernels INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/common
                      GLSL ${AQUAVIS_GLSL} OPENCL ${AQUAVIS_OPENCL})
