if(BLUEDART_BUILD_FUZZERS)
  # libFuzzer build (scripts/fuzz.sh: g++, ASan+UBSan, -fsanitize-coverage=trace-pc,trace-cmp
  # on every target): the loader target linked to Debian's libFuzzer engine through the
  # coverage shim.
  set(BLUEDART_LIBFUZZER "/usr/lib/llvm-14/lib/clang/14.0.6/lib/linux/libclang_rt.fuzzer-x86_64.a"
    CACHE FILEPATH "libFuzzer engine (Debian libclang-rt-14-dev)")
  add_executable(fuzz_mesh_loader fuzz_mesh_loader.cpp coverage_shim.cpp)
  target_include_directories(fuzz_mesh_loader PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
  target_link_libraries(fuzz_mesh_loader PRIVATE bluedart::core
    -Wl,--allow-multiple-definition ${BLUEDART_LIBFUZZER} Threads::Threads)
else()
  # Fuzz targets (libFuzzer entry points) with a standalone driver, so they build with g++ and
  # run under the sanitizers (-DBLUEDART_SANITIZE=ON). A short seeded run is part of ctest.
  add_executable(mesh_io_fuzz mesh_io_fuzz.cpp fuzz_driver.cpp)
  target_link_libraries(mesh_io_fuzz PRIVATE bluedart::core)
  add_test(NAME mesh_io_fuzz_smoke COMMAND mesh_io_fuzz --mutate 200000 --seed 7)
  set_tests_properties(mesh_io_fuzz_smoke PROPERTIES TIMEOUT 300)
endif()
