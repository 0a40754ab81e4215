# The fuzz targets: one per parser of outside input (docs/reliability.md, "Fuzzing"), each a file
# fuzz_NAME.cpp defining LLVMFuzzerTestOneInput, with its seed corpus in corpus/NAME (fuzz/make_corpus.py).
#   AQUAVIS_FUZZ=ON (Clang): fuzz_NAME, a libFuzzer executable (fuzz/run.sh runs them).
#   a normal build with tests: fuzz_NAME_replay (the same source + replay_main.cpp) and a ctest test
#     fuzz_NAME (label fuzz) that replays corpus/NAME: every committed input, every run, in every
#     build CI makes (the sanitized one too).
set(AQUAVIS_CLI_DIR ${PROJECT_SOURCE_DIR}/host/src/cli)
set(AQUAVIS_TRACK_DIR ${PROJECT_SOURCE_DIR}/host/src/track)
# OpenCV's decoders allocate what a header declares, up to 2^30 pixels (3 GiB of B,G,R), before reading
# a byte of pixel data; libFuzzer counts that as out-of-memory, and a few megapixels of mutated garbage
# take tens of ms each under ASan. A limit of 2^16 pixels keeps every input small and fast and sends
# the larger declared sizes down aquavis's "too large" path (io::decode_image_file), which is what is
# under test. fuzz/run.sh sets the same.
set(AQUAVIS_FUZZ_ENV "OPENCV_IO_MAX_IMAGE_PIXELS=65536")

function(aquavis_fuzz_target name)
  cmake_parse_arguments(arg "" "" "SOURCES;LIBS;INCLUDES" ${ARGN})
  set(sources fuzz_${name}.cpp ${arg_SOURCES})
  if(AQUAVIS_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} ${sources})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_${name}_replay)
    add_executable(${exe} ${sources} replay_main.cpp)
    add_test(NAME fuzz_${name} COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz ENVIRONMENT "${AQUAVIS_FUZZ_ENV}")
  endif()
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${arg_INCLUDES})
  target_link_libraries(${exe} PRIVATE aquavis::warnings ${arg_LIBS})
endfunction()

aquavis_fuzz_target(config_yaml LIBS aquavis::aquavis)
aquavis_fuzz_target(config_set SOURCES ${AQUAVIS_CLI_DIR}/key_options.cpp INCLUDES ${AQUAVIS_CLI_DIR}
                    LIBS aquavis::aquavis CLI11::CLI11)
aquavis_fuzz_target(groundtruth LIBS aquavis::io)
aquavis_fuzz_target(init_box SOURCES ${AQUAVIS_CLI_DIR}/box_text.cpp INCLUDES ${AQUAVIS_CLI_DIR} ${AQUAVIS_TRACK_DIR}
                    LIBS aquavis::aquavis)
aquavis_fuzz_target(board_text LIBS aquavis::aquavis)
aquavis_fuzz_target(image_decode LIBS aquavis::io)
aquavis_fuzz_target(cdnet_sequence LIBS aquavis::io ${AQUAVIS_OPENCV_IMAGE})
# detection_report writes its plots through cli_common's write_text_file (which holds stop signals).
aquavis_fuzz_target(json_names SOURCES ${AQUAVIS_CLI_DIR}/detection_report.cpp ${AQUAVIS_CLI_DIR}/json_text.cpp
                    ${AQUAVIS_CLI_DIR}/cli_common.cpp ${AQUAVIS_CLI_DIR}/stop_signals.cpp
                    INCLUDES ${AQUAVIS_CLI_DIR} LIBS aquavis::aquavis nlohmann_json::nlohmann_json fmt::fmt CLI11::CLI11
                    ${AQUAVIS_OPENCV_IMAGE})
aquavis_fuzz_target(stereo_rig LIBS aquavis::aquavis)
aquavis_fuzz_target(onnx_model INCLUDES ${AQUAVIS_TRACK_DIR} LIBS aquavis::aquavis)
