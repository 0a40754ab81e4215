# The specification: plain scalar C++, compiled without FMA contraction (aquavis::numerics, AquavisWarnings.cmake).
add_library(aquavis_reference STATIC background.cpp box_blur.cpp downscale.cpp fct.cpp morphology.cpp msrcr.cpp regions.cpp
            siam_features.cpp xcorr.cpp)
add_library(aquavis::reference ALIAS aquavis_reference)
target_include_directories(aquavis_reference PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(aquavis_reference PUBLIC aquavis::types aquavis::kernel_constants PRIVATE aquavis::warnings aquavis::numerics)
