# The aquavis library, in three layers and one umbrella target (docs/architecture.md, "Build options
# and targets"):
#   aquavis::device    the device layer: registry, ops, the CPU backend and the Vulkan / OpenCL backends
#                      that are built (AQUAVIS_WITH_*), with their embedded kernels (aquavis::kernels)
#   aquavis::pipeline  what runs on a device: detector, enhancer, pipeline, guidance, config, trackers;
#                      stereo (rig files, calibration, rectification, the matcher's host side, point clouds,
#                      voxel grid, PLY, altimeter, depth)
#   aquavis::io        files, videos, cameras and streams; CDnet / OTB scoring; the synthetic scene
#   aquavis::aquavis   all of them: the one target embedders and the command link
# Sources are globbed per folder (CONFIGURE_DEPENDS): a new file in a folder needs no CMake edit. The
# files of host/src/core are named, each in its layer; the check at the end catches one left out.

# --- aquavis::device -------------------------------------------------------------------------------
set(AQUAVIS_DEVICE_CORE src/core/device_registry.cpp src/core/region_records.cpp src/core/fault_injection.cpp)
file(GLOB AQUAVIS_DEVICE_SOURCES CONFIGURE_DEPENDS src/ops/*.cpp src/cpu/*.cpp)
if(AQUAVIS_WITH_VULKAN)
  file(GLOB AQUAVIS_VULKAN_SOURCES CONFIGURE_DEPENDS src/vulkan/*.cpp)
  list(APPEND AQUAVIS_DEVICE_SOURCES ${AQUAVIS_VULKAN_SOURCES})
endif()
if(AQUAVIS_WITH_OPENCL)
  file(GLOB AQUAVIS_OPENCL_SOURCES CONFIGURE_DEPENDS src/opencl/*.cpp)
  list(APPEND AQUAVIS_DEVICE_SOURCES ${AQUAVIS_OPENCL_SOURCES})
endif()
add_library(aquavis_device STATIC ${AQUAVIS_DEVICE_CORE} ${AQUAVIS_DEVICE_SOURCES})
add_library(aquavis::device ALIAS aquavis_device)
target_link_libraries(aquavis_device
  PUBLIC aquavis::types aquavis::reference
  PRIVATE aquavis::kernels aquavis::kernel_constants aquavis::warnings aquavis::numerics TBB::tbb Threads::Threads
          spdlog::spdlog fmt::fmt)  # spdlog: the default log sink (log_to_spdlog)
if(AQUAVIS_WITH_VULKAN)
  target_link_libraries(aquavis_device PRIVATE Vulkan::Vulkan)
endif()
if(AQUAVIS_WITH_OPENCL)
  target_link_libraries(aquavis_device PRIVATE OpenCL::OpenCL)
  target_compile_definitions(aquavis_device PRIVATE CL_TARGET_OPENCL_VERSION=120)
endif()
# Only the registry asks which backends are built (a file-level definition: the other sources compile
# the same in every variant, so ccache shares them).
set_source_files_properties(src/core/device_registry.cpp PROPERTIES
  COMPILE_DEFINITIONS "AQUAVIS_HAS_VULKAN=${AQUAVIS_HAS_VULKAN};AQUAVIS_HAS_OPENCL=${AQUAVIS_HAS_OPENCL}")
# The CPU path's hot loops: -O3 lets GCC vectorise the column passes (measured: see docs/benchmarks.md).
set_source_files_properties(src/cpu/cpu_msrcr.cpp src/cpu/cpu_stereo.cpp PROPERTIES COMPILE_OPTIONS "-O3")

# --- aquavis::pipeline -----------------------------------------------------------------------------
set(AQUAVIS_PIPELINE_CORE src/core/detector.cpp src/core/enhancer.cpp src/core/pipeline.cpp src/core/guidance.cpp
    src/core/config.cpp)
file(GLOB AQUAVIS_PIPELINE_SOURCES CONFIGURE_DEPENDS src/track/*.cpp src/stereo/*.cpp)
add_library(aquavis_pipeline STATIC ${AQUAVIS_PIPELINE_CORE} ${AQUAVIS_PIPELINE_SOURCES})
add_library(aquavis::pipeline ALIAS aquavis_pipeline)
target_link_libraries(aquavis_pipeline
  PUBLIC aquavis::device
  PRIVATE aquavis::kernel_constants aquavis::warnings aquavis::numerics Eigen3::Eigen yaml-cpp
          ${AQUAVIS_OPENCV_IMAGE} ${AQUAVIS_OPENCV_CALIB3D} ${AQUAVIS_OPENCV_DNN})
set_source_files_properties(src/track/siam_backbone.cpp PROPERTIES COMPILE_DEFINITIONS "AQUAVIS_HAS_DNN=${AQUAVIS_HAS_DNN}")
# The nano tracker's model (docs/nano.md): the shipped NanoTrack v2 pair, prepared for OpenCV 4.6 at build
# time (the head's Clip nodes rewritten), copied to the build tree and embedded as bytes with the prepare
# script's text, so that the binary runs it with no files and can prepare a --model head itself. Both
# engines read it: OpenCV dnn, and aquavis's own kernels through onnx.proto's generated reader.
set(_nano_src ${PROJECT_SOURCE_DIR}/models/nanotrack-v2)
set(_nano_out ${PROJECT_BINARY_DIR}/models/nanotrack-v2)
set(_nano_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded/nano_model_data.cpp)
set(_nano_script ${PROJECT_SOURCE_DIR}/scripts/prepare_nanotrack.py)
add_custom_command(OUTPUT ${_nano_cpp} ${_nano_out}/nanotrack_backbone_sim.onnx ${_nano_out}/nanotrack_head_sim.onnx
  COMMAND ${AQUAVIS_DEBIAN_PYTHON} ${_nano_script} embed ${_nano_src}/nanotrack_backbone_sim.onnx
          ${_nano_src}/nanotrack_head_sim.onnx ${_nano_out} ${_nano_cpp}
  DEPENDS ${_nano_script} ${_nano_src}/nanotrack_backbone_sim.onnx ${_nano_src}/nanotrack_head_sim.onnx
  COMMENT "NanoTrack v2: preparing the ONNX pair for OpenCV 4.6 and embedding it" VERBATIM)
target_sources(aquavis_pipeline PRIVATE ${_nano_cpp})
set(_aquavis_nano_defs "AQUAVIS_HAS_DNN=${AQUAVIS_HAS_DNN}" "AQUAVIS_PYTHON=\"${AQUAVIS_DEBIAN_PYTHON}\"")
# ONNX's schema -> onnx.pb.{h,cc} in the build tree (generated code: its own warnings are not ours).
set(_onnx_dir ${CMAKE_CURRENT_BINARY_DIR}/onnx_proto)
set(_onnx_generated ${_onnx_dir}/onnx.pb.cc ${_onnx_dir}/onnx.pb.h)
get_filename_component(_onnx_proto_dir ${AQUAVIS_ONNX_PROTO} DIRECTORY)
add_custom_command(OUTPUT ${_onnx_generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_onnx_dir}
  COMMAND protobuf::protoc --cpp_out=${_onnx_dir} -I${_onnx_proto_dir} ${AQUAVIS_ONNX_PROTO}
  DEPENDS ${AQUAVIS_ONNX_PROTO} COMMENT "protoc: ONNX's schema (onnx.proto)" VERBATIM)
target_sources(aquavis_pipeline PRIVATE ${_onnx_generated})
set_source_files_properties(${_onnx_generated} PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(aquavis_pipeline PRIVATE ${_onnx_dir})
target_link_libraries(aquavis_pipeline PRIVATE protobuf::libprotobuf)
set_source_files_properties(src/track/nano_model.cpp PROPERTIES COMPILE_DEFINITIONS "${_aquavis_nano_defs}")

# --- aquavis::io -----------------------------------------------------------------------------------
file(GLOB AQUAVIS_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp src/eval/*.cpp src/scene/*.cpp)
add_library(aquavis_io STATIC ${AQUAVIS_IO_SOURCES})
add_library(aquavis::io ALIAS aquavis_io)
target_link_libraries(aquavis_io
  PUBLIC aquavis::types
  PRIVATE aquavis::warnings aquavis::numerics spdlog::spdlog ${AQUAVIS_OPENCV_IMAGE} ${AQUAVIS_OPENCV_VIDEOIO})
set_source_files_properties(src/io/frame_io.cpp PROPERTIES COMPILE_DEFINITIONS "AQUAVIS_HAS_VIDEOIO=${AQUAVIS_HAS_VIDEOIO}")

# --- aquavis::aquavis ------------------------------------------------------------------------------
add_library(aquavis INTERFACE)
add_library(aquavis::aquavis ALIAS aquavis)
target_link_libraries(aquavis INTERFACE aquavis::device aquavis::pipeline aquavis::io)

# Every source of host/src/core is in one of the layers (or in aquavis::types, host/src/core/CMakeLists.txt).
file(GLOB _aquavis_core_sources RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/src/core CONFIGURE_DEPENDS src/core/*.cpp)
get_target_property(_aquavis_types_sources aquavis_types SOURCES)
foreach(src IN LISTS _aquavis_core_sources)
  if(NOT src IN_LIST _aquavis_types_sources AND NOT src/core/${src} IN_LIST AQUAVIS_DEVICE_CORE
     AND NOT src/core/${src} IN_LIST AQUAVIS_PIPELINE_CORE)
    message(FATAL_ERROR "host/src/core/${src} belongs to no target: add it to AQUAVIS_DEVICE_CORE or AQUAVIS_PIPELINE_CORE "
                        "in host/CMakeLists.txt, or to aquavis_types in host/src/core/CMakeLists.txt")
  endif()
endforeach()
