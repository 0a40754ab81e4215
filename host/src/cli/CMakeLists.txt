file(GLOB AQUAVIS_CLI_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(aquavis_cli ${AQUAVIS_CLI_SOURCES})
set_target_properties(aquavis_cli PROPERTIES OUTPUT_NAME aquavis RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(aquavis_cli PRIVATE aquavis::aquavis aquavis::bench aquavis::warnings
                      CLI11::CLI11 spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
                      ${AQUAVIS_OPENCV_IMAGE} ${AQUAVIS_OPENCV_ANCHORS})
