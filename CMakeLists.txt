cmake_minimum_required(VERSION 3.25)
project(bluedart VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BLUEDART_BUILD_TESTS "Build the GoogleTest suites" ON)
option(BLUEDART_WEB_TESTS "Browser, OpenAPI lint and answer-schema tests (node, chromium; tests/web)" ON)
option(BLUEDART_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(BLUEDART_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(BLUEDART_BUILD_FUZZERS "Build the libFuzzer targets (scripts/fuzz.sh sets this)" OFF)
option(BLUEDART_PRECOMPILE_HEADERS "Precompile the common system headers (cmake/precompiled_headers.cmake)" ON)
include(cmake/precompiled_headers.cmake)

if(BLUEDART_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(BLUEDART_BUILD_FUZZERS)
  # Edge and comparison coverage for libFuzzer, on every target (see scripts/fuzz.sh). The
  # sanitizer suites share this tree (scripts/sanitize-configure.sh): every executable links
  # the no-op callbacks (added before the flags, so not instrumented); the fuzzer's own
  # coverage shim replaces them, as an archive member is only pulled in for a symbol that
  # nothing before it defines.
  add_library(bluedart_coverage_stubs STATIC tests/fuzz/coverage_stubs.cpp)
  add_compile_options(-fsanitize-coverage=trace-pc,trace-cmp)
  link_libraries(bluedart_coverage_stubs)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# Directory holding ../shared/data, passed to tests and benchmarks; tests skip when it is absent.
set(BLUEDART_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test meshes")

add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(client)

if(BLUEDART_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(BLUEDART_BUILD_FUZZERS AND NOT BLUEDART_BUILD_TESTS)
  add_subdirectory(tests/fuzz)  # with tests on, tests/CMakeLists.txt adds it
endif()

if(BLUEDART_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
