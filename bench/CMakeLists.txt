add_library(aquavis_bench STATIC bench_placeholder.cpp)
add_library(aquavis::bench ALIAS aquavis_bench)
