# Benchmarks that need a compiled program (the scripts beside this file drive the others).
# apvt-bench-epoch times apvt_solve alone; it reads the bus stream the publishers build and
# converts it with the node's converters, so it links both (the api layer gives apvt_*).
add_executable(apvt-bench-epoch bench_epoch.cpp)
target_link_libraries(apvt-bench-epoch PRIVATE apvt_node_lib apvt_sensors)
target_compile_definitions(apvt-bench-epoch PRIVATE APVT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
