# Fuzz targets (libFuzzer entry points) with a standalone driver, so they build with g++ and
# run under the sanitizers (-DBLUEDART_SANITIZE=ON). A short seeded run is part of ctest.
add_executable(mesh_io_fuzz mesh_io_fuzz.cpp fuzz_driver.cpp)
target_link_libraries(mesh_io_fuzz PRIVATE bluedart::core)
add_test(NAME mesh_io_fuzz_smoke COMMAND mesh_io_fuzz --mutate 200000 --seed 7)
set_tests_properties(mesh_io_fuzz_smoke PROPERTIES TIMEOUT 300)

# The texture decoder (PNG/JPEG through stb_image, in this process), from the image seeds:
# a decompression bomb, truncated, palette and valid PNGs, a corrupt JPEG, GIF and BMP headers.
add_executable(image_decode_fuzz image_decode_fuzz.cpp fuzz_driver.cpp)
target_include_directories(image_decode_fuzz PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
target_link_libraries(image_decode_fuzz PRIVATE bluedart::core)
file(GLOB BLUEDART_IMAGE_SEEDS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/seeds/*.png ${CMAKE_CURRENT_SOURCE_DIR}/seeds/*.jpg
  ${CMAKE_CURRENT_SOURCE_DIR}/seeds/*.gif ${CMAKE_CURRENT_SOURCE_DIR}/seeds/*.bmp)
add_test(NAME image_decode_fuzz_smoke
  COMMAND image_decode_fuzz --mutate 100000 --seed 7 ${BLUEDART_IMAGE_SEEDS})
set_tests_properties(image_decode_fuzz_smoke PROPERTIES TIMEOUT 300)
if(BLUEDART_BUILD_FUZZERS)
  # libFuzzer target for the mesh loaders; configured by scripts/fuzz.sh only
  # (BLUEDART_BUILD_FUZZERS=ON with g++ and -fsanitize-coverage=trace-pc,trace-cmp).
  set(BLUEDART_LIBFUZZER "/usr/lib/llvm-14/lib/clang/14.0.6/lib/linux/libclang_rt.fuzzer-x86_64.a"
    CACHE FILEPATH "libFuzzer engine (Debian libclang-rt-14-dev)")

  add_executable(fuzz_mesh_loader fuzz_mesh_loader.cpp coverage_shim.cpp throwing_new.cpp)
  target_include_directories(fuzz_mesh_loader PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
  target_link_libraries(fuzz_mesh_loader PRIVATE bluedart::core
    -Wl,--allow-multiple-definition ${BLUEDART_LIBFUZZER} Threads::Threads)
endif()

add_executable(proto_fuzz proto_fuzz.cpp fuzz_driver.cpp)
target_link_libraries(proto_fuzz PRIVATE bluedart::proto)
add_test(NAME proto_fuzz_smoke
  COMMAND proto_fuzz --mutate 300000 --seed 7
    ${CMAKE_CURRENT_SOURCE_DIR}/proto_seeds/status.bin
    ${CMAKE_CURRENT_SOURCE_DIR}/proto_seeds/mesh_status.bin
    ${CMAKE_CURRENT_SOURCE_DIR}/proto_seeds/spectrum.bin
    ${CMAKE_CURRENT_SOURCE_DIR}/proto_seeds/error.bin
    ${CMAKE_CURRENT_SOURCE_DIR}/proto_seeds/query.bin
    ${CMAKE_CURRENT_SOURCE_DIR}/proto_seeds/list.bin
    ${CMAKE_CURRENT_SOURCE_DIR}/proto_seeds/wait.bin)
set_tests_properties(proto_fuzz_smoke PROPERTIES TIMEOUT 300)
