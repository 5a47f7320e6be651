# Fuzz targets (libFuzzer entry points) with a standalone driver, so they build with g++ and
# run under the sanitizers (-DBLUEDART_SANITIZE=ON). A short seeded run is part of ctest.
add_executable(mesh_io_fuzz mesh_io_fuzz.cpp fuzz_driver.cpp)
target_link_libraries(mesh_io_fuzz PRIVATE bluedart::core)
add_test(NAME mesh_io_fuzz_smoke COMMAND mesh_io_fuzz --mutate 200000 --seed 7)
set_tests_properties(mesh_io_fuzz_smoke PROPERTIES TIMEOUT 300)

add_executable(proto_fuzz proto_fuzz.cpp fuzz_driver.cpp)
target_link_libraries(proto_fuzz PRIVATE bluedart::proto)
add_test(NAME proto_fuzz_smoke
  COMMAND proto_fuzz --mutate 300000 --seed 7
    ${CMAKE_CURRENT_SOURCE_DIR}/proto_seeds/status.bin
    ${CMAKE_CURRENT_SOURCE_DIR}/proto_seeds/spectrum.bin
    ${CMAKE_CURRENT_SOURCE_DIR}/proto_seeds/error.bin
    ${CMAKE_CURRENT_SOURCE_DIR}/proto_seeds/query.bin)
set_tests_properties(proto_fuzz_smoke PROPERTIES TIMEOUT 300)
