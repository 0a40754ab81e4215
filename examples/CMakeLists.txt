# Programs that embed the library. This file works both inside the aquavis build and on its own
# against an installed aquavis (cmake -S examples -DCMAKE_PREFIX_PATH=<prefix>).
cmake_minimum_required(VERSION 3.25)
if(NOT TARGET aquavis::aquavis)
  project(aquavis_examples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  find_package(aquavis REQUIRED)
endif()
add_executable(enhance_frames enhance_frames.cpp)
target_link_libraries(enhance_frames PRIVATE aquavis::aquavis)
add_executable(track_target track_target.cpp)
target_link_libraries(track_target PRIVATE aquavis::aquavis)
