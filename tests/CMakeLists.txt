# GoogleTest suites, one folder per module. Tests needing ../shared/data skip when it is absent.

# bluedart_add_test(NAME [MEASURES] SOURCES... LIBS...): one GoogleTest executable, discovered
# by CTest. A suite's own code is compiled at -O1 in the optimised builds: it mostly calls the
# libraries (built with the build's flags) and compiles a third faster so (GoogleTest's and
# nlohmann JSON's templates). MEASURES marks the suites whose own code does the heavy work (the
# reference metric of tests/support): they keep the build's optimisation.
function(bluedart_add_test name)
  cmake_parse_arguments(ARG "MEASURES" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  if(NOT ARG_MEASURES)
    target_compile_options(${name} PRIVATE $<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:-O1>)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    BLUEDART_SHARED_DATA_DIR="${BLUEDART_SHARED_DATA_DIR}"
    BLUEDART_GLTF_VALIDATOR_DIR="${PROJECT_SOURCE_DIR}/tests/gltf_validator")
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${ARG_PROPERTIES})
endfunction()

# Answers the service tests receive are logged here (tests/server/answer_log.h) and checked
# against proto/openapi.yaml afterwards (tests/web: openapi_answers).
set(BLUEDART_ANSWER_LOG_DIR ${CMAKE_BINARY_DIR}/tests/answer_log)
if(BLUEDART_WEB_TESTS)
  set(BLUEDART_ANSWER_LOG_PROPERTIES
    ENVIRONMENT BLUEDART_ANSWER_LOG_DIR=${BLUEDART_ANSWER_LOG_DIR}
    FIXTURES_REQUIRED answer_log_reset FIXTURES_SETUP answer_log)
endif()

add_subdirectory(core)
add_subdirectory(fuzz)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(client)
if(BLUEDART_WEB_TESTS)
  add_subdirectory(web)
endif()
