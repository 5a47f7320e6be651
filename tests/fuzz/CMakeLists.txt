# libFuzzer target for the mesh loaders; configured by scripts/fuzz.sh only
# (BLUEDART_BUILD_FUZZERS=ON with g++ and -fsanitize-coverage=trace-pc,trace-cmp).
set(BLUEDART_LIBFUZZER "/usr/lib/llvm-14/lib/clang/14.0.6/lib/linux/libclang_rt.fuzzer-x86_64.a"
  CACHE FILEPATH "libFuzzer engine (Debian libclang-rt-14-dev)")

add_executable(fuzz_mesh_loader fuzz_mesh_loader.cpp coverage_shim.cpp)
target_include_directories(fuzz_mesh_loader PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
target_link_libraries(fuzz_mesh_loader PRIVATE bluedart::core
  -Wl,--allow-multiple-definition ${BLUEDART_LIBFUZZER} Threads::Threads)
