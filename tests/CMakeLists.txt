# GoogleTest suites, one folder per module. Tests needing ../shared/data skip when it is absent.

# bluedart_add_test(NAME SOURCES... LIBS...): one GoogleTest executable, discovered by CTest.
function(bluedart_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    BLUEDART_SHARED_DATA_DIR="${BLUEDART_SHARED_DATA_DIR}")
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(core)
add_subdirectory(fuzz)
