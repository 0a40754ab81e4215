find_package(GTest REQUIRED)
include(GoogleTest)

add_library(aquavis_test_support STATIC support/backends.cpp support/test_images.cpp support/exact_msrcr.cpp)
target_include_directories(aquavis_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aquavis_test_support PUBLIC aquavis::aquavis aquavis::kernel_constants GTest::gtest ${AQUAVIS_OPENCV_IMAGE}
                      PRIVATE aquavis::warnings aquavis::numerics)
# Which backends this build has (AQUAVIS_WITH_*): a case per backend either way, skipped when not built.
set_source_files_properties(support/backends.cpp PROPERTIES
  COMPILE_DEFINITIONS "AQUAVIS_HAS_VULKAN=${AQUAVIS_HAS_VULKAN};AQUAVIS_HAS_OPENCL=${AQUAVIS_HAS_OPENCL}")

# Tests run with the Vulkan validation layer on; any validation message fails the test. Not in a sanitized
# build (AQUAVIS_SANITIZE): the loader unloads the layer at vkDestroyInstance, leaving allocations that
# LeakSanitizer reports from an unnamed module, which no suppression can name; the plain build runs every
# test under the layer.
set(aquavis_test_validation 1)
if(AQUAVIS_SANITIZE)
  set(aquavis_test_validation 0)
endif()
set(AQUAVIS_TEST_ENV "AQUAVIS_VULKAN_VALIDATION=${aquavis_test_validation}" "AQUAVIS_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache"
    "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache/pocl")

function(aquavis_test name label)
  add_executable(${name} ${ARGN})
  # aquavis::numerics: the tests compute expected values that must match the reference bit for bit.
  target_link_libraries(${name} PRIVATE aquavis_test_support GTest::gtest_main aquavis::warnings aquavis::numerics)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} ENVIRONMENT "${AQUAVIS_TEST_ENV}" DISCOVERY_TIMEOUT 60)
endfunction()

aquavis_test(reference_msrcr_test reference reference/msrcr_reference_test.cpp reference/box_blur_test.cpp)
aquavis_test(reference_background_test reference reference/background_reference_test.cpp reference/post_processing_test.cpp)
aquavis_test(otb_test reference reference/otb_test.cpp reference/vot_test.cpp)
aquavis_test(synthetic_scene_test reference reference/synthetic_scene_test.cpp)
aquavis_test(stereo_reference_test reference reference/stereo_reference_test.cpp)
aquavis_test(stereo_geometry_test reference reference/stereo_geometry_test.cpp reference/point_cloud_test.cpp)
aquavis_test(background_parity_test parity parity/background_parity_test.cpp)
aquavis_test(regions_parity_test parity parity/regions_parity_test.cpp)
aquavis_test(stereo_parity_test parity parity/stereo_parity_test.cpp)
aquavis_test(detector_test parity parity/detector_test.cpp)
aquavis_test(fct_parity_test parity parity/fct_parity_test.cpp)
aquavis_test(tracker_test parity parity/tracker_test.cpp)
aquavis_test(siam_parity_test parity parity/siam_parity_test.cpp)
aquavis_test(nn_parity_test parity parity/nn_parity_test.cpp)
# Rectification: remap and debayer against the reference and OpenCV, the Rectifier, rig files (issue 17).
aquavis_test(remap_parity_test parity parity/remap_parity_test.cpp)
aquavis_test(debayer_parity_test parity parity/debayer_parity_test.cpp)
aquavis_test(rectifier_test parity parity/rectifier_test.cpp)
aquavis_test(stereo_rig_test reference reference/stereo_rig_test.cpp)
foreach(t remap_parity_test rectifier_test stereo_rig_test)
  target_link_libraries(${t} PRIVATE ${AQUAVIS_OPENCV_CALIB3D})
endforeach()
# The backbone test writes its ONNX model with Debian's python3 (python3-onnx), not a virtualenv's.
find_program(AQUAVIS_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT AQUAVIS_DEBIAN_PYTHON)
  set(AQUAVIS_DEBIAN_PYTHON python3)
endif()
if(AQUAVIS_WITH_DNN)
  aquavis_test(siam_backbone_test parity parity/siam_backbone_test.cpp)
  target_compile_definitions(siam_backbone_test PRIVATE AQUAVIS_PYTHON="${AQUAVIS_DEBIAN_PYTHON}"
                             AQUAVIS_TINY_BACKBONE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/siam/make_tiny_backbone.py")
  # The nano tracker needs the shipped model (it ships, so these run in CI). MEAN_IOU_FLOOR: measured
  # 0.798 on the synthetic scene (2-vCPU VM, OpenCV 4.6), the floor well below it.
  aquavis_test(nano_tracker_test parity parity/nano_tracker_test.cpp)
  target_compile_definitions(nano_tracker_test PRIVATE AQUAVIS_NANO_MODEL_DIR="${PROJECT_SOURCE_DIR}/models/nanotrack-v2"
                             MEAN_IOU_FLOOR=0.65)
  aquavis_test(nano_engine_test parity parity/nano_engine_test.cpp)
  aquavis_test(data_nano_test data data/nano_data_test.cpp)
  aquavis_test(data_nano_parity_test data data/nano_parity_data_test.cpp)
  target_link_libraries(data_nano_test PRIVATE ${AQUAVIS_OPENCV_ANCHORS})
endif()
aquavis_test(siam_tracker_test parity parity/siam_tracker_test.cpp)
aquavis_test(pipeline_test parity parity/pipeline_test.cpp)
aquavis_test(pipeline_uploads_test parity parity/pipeline_uploads_test.cpp)
aquavis_test(concurrency_test parity parity/concurrency_test.cpp)  # two pipelines on one device at once (issue 18)
aquavis_test(reference_fidelity_test reference reference/msrcr_fidelity_test.cpp)
aquavis_test(msrcr_parity_test parity parity/msrcr_parity_test.cpp)
aquavis_test(device_test device parity/device_test.cpp)
aquavis_test(op_families_test device parity/op_families_test.cpp)
aquavis_test(cpu_threads_test device parity/cpu_threads_test.cpp)
target_link_libraries(cpu_threads_test PRIVATE TBB::tbb)
aquavis_test(cli_test cli cli/cli_test.cpp)
target_compile_definitions(cli_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
target_link_libraries(cli_test PRIVATE nlohmann_json::nlohmann_json ${AQUAVIS_OPENCV_VIDEOIO})
# Its one video test needs videoio; without it, the test that a video is a clear error instead.
set_source_files_properties(cli/cli_test.cpp PROPERTIES COMPILE_DEFINITIONS "AQUAVIS_HAS_VIDEOIO=${AQUAVIS_HAS_VIDEOIO}")
add_dependencies(cli_test aquavis_cli)
# The bad-input table (docs/reliability.md, "Bad input"): every row's exit code, message and what stays written.
aquavis_test(bad_input_test cli cli/bad_input_test.cpp)
target_compile_definitions(bad_input_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
find_package(ZLIB REQUIRED)  # the test deflates a 20000 x 20000 PNG of its own
target_link_libraries(bad_input_test PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB ${AQUAVIS_OPENCV_VIDEOIO})
# Without OpenCV dnn (AQUAVIS_WITH_DNN=OFF) a siam backbone is refused whatever the file: its rows expect that.
set(aquavis_has_dnn 0)
if(AQUAVIS_WITH_DNN)
  set(aquavis_has_dnn 1)
endif()
set_source_files_properties(cli/bad_input_test.cpp PROPERTIES
  COMPILE_DEFINITIONS "AQUAVIS_HAS_VIDEOIO=${AQUAVIS_HAS_VIDEOIO};AQUAVIS_HAS_DNN=${aquavis_has_dnn}")
set_source_files_properties(parity/siam_tracker_test.cpp PROPERTIES COMPILE_DEFINITIONS "AQUAVIS_HAS_DNN=${aquavis_has_dnn}")
add_dependencies(bad_input_test aquavis_cli)
# run's summary histogram, compiled from the command's source (the command is an executable, not a library).
aquavis_test(latency_histogram_test cli cli/latency_histogram_test.cpp ${PROJECT_SOURCE_DIR}/host/src/cli/latency_histogram.cpp)
target_include_directories(latency_histogram_test PRIVATE ${PROJECT_SOURCE_DIR}/host/src/cli)
aquavis_test(stereo_cli_test cli cli/stereo_cli_test.cpp)
target_compile_definitions(stereo_cli_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
target_link_libraries(stereo_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(stereo_cli_test aquavis_cli)
aquavis_test(run_stereo_test cli cli/run_stereo_test.cpp)  # `aquavis run` with a stereo source (image folders only)
target_compile_definitions(run_stereo_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
target_link_libraries(run_stereo_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(run_stereo_test aquavis_cli)
if(AQUAVIS_WITH_VIDEOIO)  # `aquavis run` on videos, cameras and streams
  aquavis_test(run_test cli cli/run_test.cpp)
  target_compile_definitions(run_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
  target_link_libraries(run_test PRIVATE nlohmann_json::nlohmann_json Threads::Threads ${AQUAVIS_OPENCV_VIDEOIO})
  add_dependencies(run_test aquavis_cli)
endif()
# Device faults injected at the backends' seam (issue 18): the Error of each point, in-process and through
# `aquavis run` (exit codes, outputs kept, --reconnect); the CPU backend's memory guard.
aquavis_test(fault_injection_test parity parity/fault_injection_test.cpp)
aquavis_test(cpu_memory_guard_test device parity/cpu_memory_guard_test.cpp)
target_compile_definitions(cpu_memory_guard_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
target_link_libraries(cpu_memory_guard_test PRIVATE ${AQUAVIS_OPENCV_IMAGE})
add_dependencies(cpu_memory_guard_test aquavis_cli)
aquavis_test(device_fault_test cli cli/device_fault_test.cpp)
target_compile_definitions(device_fault_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
target_link_libraries(device_fault_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(device_fault_test aquavis_cli)
if(AQUAVIS_WITH_VIDEOIO)  # a live MJPEG stream from an FFmpeg server the test starts and kills
  aquavis_test(live_stream_test cli cli/live_stream_test.cpp)
  target_compile_definitions(live_stream_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
  target_link_libraries(live_stream_test PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(live_stream_test aquavis_cli)
endif()
aquavis_test(config_test cli cli/config_test.cpp)
aquavis_test(calibrate_test cli cli/calibrate_test.cpp)
target_compile_definitions(calibrate_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
target_link_libraries(calibrate_test PRIVATE ${AQUAVIS_OPENCV_CALIB3D})
add_dependencies(calibrate_test aquavis_cli)
aquavis_test(bench_test cli cli/bench_test.cpp)
target_compile_definitions(bench_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
target_link_libraries(bench_test PRIVATE nlohmann_json::nlohmann_json)
if(AQUAVIS_WITH_DNN)  # the track stage's nano rows
  target_compile_definitions(bench_test PRIVATE AQUAVIS_WITH_DNN)
endif()
add_dependencies(bench_test aquavis_cli)
aquavis_test(data_enhancement_test data data/enhancement_data_test.cpp)

# The exported package: install into a scratch prefix, then build the examples against it on their own.
add_test(NAME package_consumer
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer -DSANITIZE=${AQUAVIS_SANITIZE} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/consume.cmake)
set_tests_properties(package_consumer PROPERTIES LABELS package TIMEOUT 600)

aquavis_test(data_detection_test data data/detection_data_test.cpp)
aquavis_test(data_tracking_test data data/tracking_data_test.cpp)
aquavis_test(data_eval_detect_test data data/eval_detect_data_test.cpp)
aquavis_test(data_stereo_calibration_test data data/stereo_calibration_data_test.cpp)
target_compile_definitions(data_stereo_calibration_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
target_link_libraries(data_stereo_calibration_test PRIVATE ${AQUAVIS_OPENCV_CALIB3D})
add_dependencies(data_stereo_calibration_test aquavis_cli)
target_compile_definitions(data_eval_detect_test PRIVATE AQUAVIS_EXE="$<TARGET_FILE:aquavis_cli>")
target_link_libraries(data_eval_detect_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(data_eval_detect_test aquavis_cli)

# The OpenCL kernels' GPU code path (one column per work-item, tiled transpose, global atomics, one
# work-item per stereo path line), forced on PoCL so that CI checks it bit for bit too (the default on CPU
# devices is the vectorised path, and the stereo paths in two row-by-row sweeps).
if(AQUAVIS_WITH_OPENCL)
  foreach(family msrcr background regions fct siam remap debayer stereo)
    add_test(NAME ${family}_parity_opencl_gpu_path COMMAND ${family}_parity_test --gtest_filter=*opencl*)
    set_tests_properties(${family}_parity_opencl_gpu_path PROPERTIES LABELS parity
      ENVIRONMENT "${AQUAVIS_TEST_ENV};AQUAVIS_OPENCL_TUNING=vec=1,unroll=1,fused=0,parts=0,sweeps=0")
  endforeach()
endif()
