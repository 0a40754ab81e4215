# Plain types used by every layer (image descriptions, errors, parameters).
add_library(aquavis_types STATIC types.cpp param_ranges.cpp)
add_library(aquavis::types ALIAS aquavis_types)
target_include_directories(aquavis_types PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/host/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(aquavis_types PRIVATE aquavis::kernel_constants aquavis::warnings)

