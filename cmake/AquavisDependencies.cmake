# The dependencies of aquavis, all Debian 12 packages, and the optional parts (AQUAVIS_WITH_*): a part
# that is ON and whose dependency is missing stops the configure, naming the option and the package.
# Sets, for the targets:
#   AQUAVIS_HAS_VULKAN / _OPENCL / _VIDEOIO / _DNN  1 or 0, the values of the compile definitions of the
#                                                   same names (used by the few files that guard a part)
#   AQUAVIS_OPENCV_IMAGE     OpenCV core, imgproc, imgcodecs: what the library needs in every build
#   AQUAVIS_OPENCV_CALIB3D   OpenCV calib3d: stereo calibration and the rectification maps (host/src/stereo)
#   AQUAVIS_OPENCV_ANCHORS   OpenCV video, bgsegm, tracking, calib3d: the CLI's and the bench's anchors (MOG, KCF, StereoSGBM, ...)
#   AQUAVIS_OPENCV_VIDEOIO / AQUAVIS_OPENCV_DNN  opencv_videoio / opencv_dnn, or empty when the part is OFF
include(FeatureSummary)

# Stops the configure: OPTION is ON but WHAT (its dependency) is not installed.
function(aquavis_missing_dependency option what packages)
  message(FATAL_ERROR "${option} is ON but ${what} was not found.\n"
                      "Install it (Debian 12: sudo apt-get install ${packages}), or configure with -D${option}=OFF "
                      "to build aquavis without it.")
endfunction()

# --- Backends ------------------------------------------------------------------------------------
if(AQUAVIS_WITH_VULKAN)
  find_package(Vulkan 1.2 COMPONENTS glslangValidator)
  if(NOT Vulkan_FOUND)
    aquavis_missing_dependency(AQUAVIS_WITH_VULKAN "Vulkan 1.2 (headers, loader and glslangValidator)"
                               "libvulkan-dev glslang-tools")
  endif()
  find_program(AQUAVIS_SPIRV_VAL spirv-val)
  if(NOT AQUAVIS_SPIRV_VAL)
    aquavis_missing_dependency(AQUAVIS_WITH_VULKAN "spirv-val (the SPIR-V validator of the kernels' build)" "spirv-tools")
  endif()
endif()
if(AQUAVIS_WITH_OPENCL)
  find_package(OpenCL 1.2)
  # (FindOpenCL says "found" for a cached include folder without CL/cl.h: check the header too.)
  if(NOT OpenCL_FOUND OR NOT EXISTS "${OpenCL_INCLUDE_DIR}/CL/cl.h")
    aquavis_missing_dependency(AQUAVIS_WITH_OPENCL "OpenCL 1.2 (headers and the ICD loader)" "ocl-icd-opencl-dev opencl-headers")
  endif()
endif()

# --- OpenCV --------------------------------------------------------------------------------------
# The OpenCV modules the build options add; AquavisInstall.cmake asks an embedder's build for the same.
set(AQUAVIS_OPENCV_OPTION_COMPONENTS)
if(AQUAVIS_WITH_VIDEOIO)
  list(APPEND AQUAVIS_OPENCV_OPTION_COMPONENTS videoio)
endif()
if(AQUAVIS_WITH_DNN)
  list(APPEND AQUAVIS_OPENCV_OPTION_COMPONENTS dnn)
endif()
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d video bgsegm tracking
             OPTIONAL_COMPONENTS ${AQUAVIS_OPENCV_OPTION_COMPONENTS})
set(AQUAVIS_OPENCV_IMAGE opencv_core opencv_imgproc opencv_imgcodecs)
set(AQUAVIS_OPENCV_CALIB3D opencv_calib3d)  # Debian 12: libopencv-calib3d-dev (part of libopencv-dev)
set(AQUAVIS_OPENCV_ANCHORS opencv_video opencv_bgsegm opencv_tracking opencv_calib3d)
set(AQUAVIS_OPENCV_VIDEOIO)
set(AQUAVIS_OPENCV_DNN)
if(AQUAVIS_WITH_VIDEOIO)
  if(NOT OpenCV_videoio_FOUND)
    aquavis_missing_dependency(AQUAVIS_WITH_VIDEOIO "OpenCV's videoio module (video files, cameras, streams)"
                               "libopencv-videoio-dev")
  endif()
  set(AQUAVIS_OPENCV_VIDEOIO opencv_videoio)
endif()
if(AQUAVIS_WITH_DNN)
  if(NOT OpenCV_dnn_FOUND)
    aquavis_missing_dependency(AQUAVIS_WITH_DNN "OpenCV's dnn module (ONNX siam backbones)" "libopencv-dnn-dev")
  endif()
  set(AQUAVIS_OPENCV_DNN opencv_dnn)
endif()

# --- Always needed -------------------------------------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(TBB REQUIRED)  # oneTBB: the CPU backend's threads
find_package(Threads REQUIRED)

# The nano tracker's model (docs/nano.md). Its ONNX files are read with protobuf and ONNX's own schema,
# onnx.proto, as python3-onnx installs it; the build embeds the shipped pair (scripts/prepare_nanotrack.py)
# with Debian's python3 and python3-onnx, not a virtualenv's, and the OpenCV path runs the same script on
# a --model head that OpenCV 4.6 refuses.
find_package(Protobuf 3.12 REQUIRED)
find_program(AQUAVIS_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT AQUAVIS_DEBIAN_PYTHON)
  find_program(AQUAVIS_DEBIAN_PYTHON NAMES python3)
endif()
if(AQUAVIS_DEBIAN_PYTHON)
  execute_process(COMMAND ${AQUAVIS_DEBIAN_PYTHON} -c "import onnx, os; print(os.path.dirname(onnx.__file__))"
                  RESULT_VARIABLE _aquavis_onnx_rc OUTPUT_VARIABLE _aquavis_onnx_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT AQUAVIS_DEBIAN_PYTHON OR NOT _aquavis_onnx_rc EQUAL 0 OR NOT EXISTS "${_aquavis_onnx_dir}/onnx.proto")
  message(FATAL_ERROR "python3 with the onnx module (its onnx.proto and the NanoTrack model's embed step) was not found.\n"
                      "Install it (Debian 12: sudo apt-get install python3-onnx).")
endif()
set(AQUAVIS_ONNX_PROTO "${_aquavis_onnx_dir}/onnx.proto" CACHE FILEPATH "ONNX's schema, onnx.proto (python3-onnx)")

foreach(part VULKAN OPENCL VIDEOIO DNN)
  if(AQUAVIS_WITH_${part})
    set(AQUAVIS_HAS_${part} 1)
  else()
    set(AQUAVIS_HAS_${part} 0)
  endif()
endforeach()

add_feature_info(backend-vulkan AQUAVIS_WITH_VULKAN "the Vulkan backend: GLSL kernels -> validated SPIR-V (AQUAVIS_WITH_VULKAN)")
add_feature_info(backend-opencl AQUAVIS_WITH_OPENCL "the OpenCL backend: OpenCL C 1.2 kernels (AQUAVIS_WITH_OPENCL)")
add_feature_info(opencv-videoio AQUAVIS_WITH_VIDEOIO "video files, V4L2 cameras and network streams via OpenCV videoio (AQUAVIS_WITH_VIDEOIO)")
add_feature_info(opencv-dnn AQUAVIS_WITH_DNN "ONNX siam backbones and the nano tracker via OpenCV dnn (AQUAVIS_WITH_DNN)")

# Called at the end of the top-level CMakeLists.txt: which backends and features this build has.
function(aquavis_feature_summary)
  if(AQUAVIS_TOP_LEVEL)
    feature_summary(WHAT ENABLED_FEATURES DISABLED_FEATURES
                    DESCRIPTION "aquavis ${PROJECT_VERSION} (the CPU backend is always built), optional parts:")
  endif()
endfunction()
