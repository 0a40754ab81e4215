# The harness behind `aquavis bench` (a static library the CLI links). No benchmark framework: plain
# steady_clock loops, stats and reports in bench/*.cpp. One file per responsibility:
#   bench.cpp           orchestration: options, devices, stage table, ratios to the anchor
#   stages.cpp          stage name -> runner table; stage_<name>.cpp one runner per stage
#   measure.cpp         setup / warm-up / timed-frame loops, samples -> row
#   stats.cpp           median and percentiles
#   anchor_msrcr.cpp    the OpenCV MSRCR anchor of the enhance stage
#   anchor_background.cpp the frames and OpenCV anchors (MOG, MOG2 CPU/OpenCL) of the gmm and detect stages
#   synthetic_frame.cpp the deterministic test frame
#   machine.cpp         CPU, memory, OS, compiler, OpenCV, commit, devices
#   report.cpp          table, JSON, markdown
add_library(aquavis_bench STATIC
  bench.cpp stages.cpp stage_enhance.cpp stage_gmm.cpp stage_detect.cpp stage_track.cpp measure.cpp stats.cpp anchor_msrcr.cpp
  anchor_background.cpp synthetic_frame.cpp
  machine.cpp report.cpp)
add_library(aquavis::bench ALIAS aquavis_bench)
target_include_directories(aquavis_bench PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(aquavis_bench
  PUBLIC aquavis::aquavis nlohmann_json::nlohmann_json
  PRIVATE aquavis::warnings ${OpenCV_LIBS} fmt::fmt spdlog::spdlog)

# The commit the numbers were measured on, fixed at configure time ("unknown" outside a git checkout).
set(AQUAVIS_GIT_COMMIT "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short HEAD
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  RESULT_VARIABLE _aquavis_git_rc OUTPUT_VARIABLE _aquavis_git_out
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_aquavis_git_rc EQUAL 0 AND NOT _aquavis_git_out STREQUAL "")
    set(AQUAVIS_GIT_COMMIT "${_aquavis_git_out}")
  endif()
endif()
set_property(SOURCE machine.cpp APPEND PROPERTY COMPILE_DEFINITIONS "AQUAVIS_GIT_COMMIT=\"${AQUAVIS_GIT_COMMIT}\"")
# Re-stamp the commit after each commit (the index changes), so benchmark files never name a stale one.
if(EXISTS ${PROJECT_SOURCE_DIR}/.git/index)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/.git/index)
endif()
