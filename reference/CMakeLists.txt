# The specification: plain scalar C++, compiled without FMA contraction (aquavis::numerics, AquavisWarnings.cmake).
# Globbed: a new family's reference needs no edit here.
file(GLOB AQUAVIS_REFERENCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(aquavis_reference STATIC ${AQUAVIS_REFERENCE_SOURCES})
add_library(aquavis::reference ALIAS aquavis_reference)
target_include_directories(aquavis_reference PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(aquavis_reference PUBLIC aquavis::types aquavis::kernel_constants PRIVATE aquavis::warnings aquavis::numerics)
