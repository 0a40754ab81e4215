# The harness behind `aquavis bench` (a static library the CLI links). No benchmark framework: plain
# steady_clock loops, stats and reports in bench/*.cpp. One file per responsibility:
#   bench.cpp             orchestration: options, setup probes, devices, stage table, ratios to the anchor
#   stages.cpp            the stage table; stage_<name>.cpp one stage each (its jobs, anchors, setup probe)
#   measure.cpp           FrameJob, setup / warm-up / timed-frame loops, samples -> row
#   stats.cpp             median and percentiles
#   setup_probe.cpp       cold / warm creation in forked child processes with private caches
#   scene_frames.cpp      the synthetic scene's frames, rendered once per size for every stage
#   anchor_msrcr.cpp      the OpenCV MSRCR anchor of the enhance stage (and of the pipeline stage)
#   anchor_background.cpp the OpenCV anchors (MOG, MOG2 CPU/OpenCL) of the gmm and detect stages
#   synthetic_frame.cpp   the deterministic frame of the enhance stage
#   machine.cpp           CPU, memory, OS, compiler, OpenCV, commit, devices
#   targets.cpp           the issues' speed targets, checked on the rows
#   report.cpp            table, JSON, markdown
#   plot.cpp              frames/s by stage and backend (PNG, drawn with OpenCV)
add_library(aquavis_bench STATIC
  bench.cpp stages.cpp stage_enhance.cpp stage_gmm.cpp stage_detect.cpp stage_track.cpp stage_xcorr.cpp stage_pipeline.cpp stage_stereo.cpp
  measure.cpp stats.cpp setup_probe.cpp scene_frames.cpp anchor_msrcr.cpp anchor_background.cpp synthetic_frame.cpp
  machine.cpp targets.cpp report.cpp plot.cpp)
add_library(aquavis::bench ALIAS aquavis_bench)
# The track stage's cpu_nano_opencv row (the nano networks through OpenCV DNN) exists where DNN is built.
set_source_files_properties(stage_track.cpp PROPERTIES COMPILE_DEFINITIONS "AQUAVIS_HAS_DNN=${AQUAVIS_HAS_DNN}")
target_include_directories(aquavis_bench PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(aquavis_bench PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(aquavis_bench
  PUBLIC aquavis::aquavis nlohmann_json::nlohmann_json
  PRIVATE aquavis::warnings ${AQUAVIS_OPENCV_IMAGE} ${AQUAVIS_OPENCV_ANCHORS} fmt::fmt spdlog::spdlog)

# The commit the numbers were measured on, stamped at every build (a configure-time stamp goes stale
# after the next commit or edit); "-dirty" when tracked files differ from it, "unknown" without git.
find_package(Git QUIET)
set(_aquavis_commit_header ${CMAKE_CURRENT_BINARY_DIR}/generated/aquavis_commit.hpp)
add_custom_target(aquavis_bench_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${_aquavis_commit_header}
          -DGIT_EXECUTABLE=${GIT_EXECUTABLE} -P ${PROJECT_SOURCE_DIR}/cmake/AquavisCommit.cmake
  BYPRODUCTS ${_aquavis_commit_header}
  COMMENT "" VERBATIM)
add_dependencies(aquavis_bench aquavis_bench_commit)
