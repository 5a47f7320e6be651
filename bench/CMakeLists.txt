# Benchmarks: plain programs printing tables (figures in the README come from them).
add_executable(bluedart_bench sampler_bench.cpp)
target_compile_definitions(bluedart_bench PRIVATE BLUEDART_SHARED_DATA_DIR="${BLUEDART_SHARED_DATA_DIR}")
target_link_libraries(bluedart_bench PRIVATE bluedart::core)

add_executable(bluedart_spectrum_bench spectrum_bench.cpp)
target_link_libraries(bluedart_spectrum_bench PRIVATE bluedart::core)
add_executable(bluedart_service_bench service_bench.cpp)
target_compile_definitions(bluedart_service_bench PRIVATE
  BLUEDART_SHARED_DATA_DIR="${BLUEDART_SHARED_DATA_DIR}")
target_link_libraries(bluedart_service_bench PRIVATE bluedart::server bluedart::client)

# Reading on several threads against one (ReadOptions::threads), on the files given.
add_executable(bluedart_read_bench read_bench.cpp)
target_link_libraries(bluedart_read_bench PRIVATE bluedart::core)

find_package(draco REQUIRED)  # the decode benchmark encodes its own inputs
add_executable(bluedart_decode_bench decode_bench.cpp)
target_link_libraries(bluedart_decode_bench PRIVATE bluedart::core draco::draco_static)
target_include_directories(bluedart_decode_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# The Redis store against the embedded one; starts its own redis-server and worker processes.
add_executable(bluedart_redis_bench redis_bench.cpp)
target_include_directories(bluedart_redis_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(bluedart_redis_bench PRIVATE
  BLUEDART_SERVER_BINARY="$<TARGET_FILE:bluedart-server>")
target_link_libraries(bluedart_redis_bench PRIVATE bluedart::server bluedart::client)
add_dependencies(bluedart_redis_bench bluedart-server)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_executable(bluedart_connection_bench connection_bench.cpp)
target_link_libraries(bluedart_connection_bench PRIVATE bluedart::server bluedart::client
  PkgConfig::HTTPLIB)
target_include_directories(bluedart_connection_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)


# Spacing quality in the tests' reference metric, the paper's sampler against ours.
add_executable(bluedart_spacing_bench spacing_bench.cpp)
target_compile_definitions(bluedart_spacing_bench PRIVATE
  BLUEDART_SHARED_DATA_DIR="${BLUEDART_SHARED_DATA_DIR}")
target_link_libraries(bluedart_spacing_bench PRIVATE bluedart::core GTest::gtest)
target_include_directories(bluedart_spacing_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# The attribute stage against the sampling it follows, on the shared textured assets.
add_executable(bluedart_attribute_bench attribute_bench.cpp)
target_compile_definitions(bluedart_attribute_bench PRIVATE
  BLUEDART_SHARED_DATA_DIR="${BLUEDART_SHARED_DATA_DIR}")
target_link_libraries(bluedart_attribute_bench PRIVATE bluedart::core)
