# Benchmarks: plain programs printing tables (figures in the README come from them).
add_executable(bluedart_bench sampler_bench.cpp)
target_compile_definitions(bluedart_bench PRIVATE BLUEDART_SHARED_DATA_DIR="${BLUEDART_SHARED_DATA_DIR}")
target_link_libraries(bluedart_bench PRIVATE bluedart::core)
