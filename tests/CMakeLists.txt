# GoogleTest suites, one folder per module. Tests needing ../shared/data skip when it is absent.

# A suite's own code is compiled at -O1 in the optimised builds: it mostly calls the libraries
# (built with the build's flags) and compiles a third faster so (GoogleTest's and nlohmann JSON's
# templates). MEASURES marks the suites whose own code does the heavy work (the reference metric
# of tests/support): they keep the build's optimisation.
function(bluedart_test_options target measures)
  if(NOT measures)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:-O1>)
  endif()
endfunction()

# The suites' precompiled headers, one per set of flags and include path: GoogleTest and the
# standard library, with Eigen for the core suites or nlohmann JSON for those that link it
# (directly or through proto, server or client). Each is built once, in a host target compiled
# with its group's flags (cmake/precompiled_headers.cmake).
if(BLUEDART_PRECOMPILE_HEADERS)
  find_package(nlohmann_json 3 REQUIRED)
  foreach(group core measures json)
    add_library(bluedart_test_pch_${group} OBJECT support/pch_host.cpp)
    string(COMPARE EQUAL ${group} measures measures)
    bluedart_test_options(bluedart_test_pch_${group} ${measures})
    target_compile_features(bluedart_test_pch_${group} PRIVATE cxx_std_23)
    target_link_libraries(bluedart_test_pch_${group} PRIVATE GTest::gtest)
  endforeach()
  target_link_libraries(bluedart_test_pch_core PRIVATE bluedart::core)
  target_link_libraries(bluedart_test_pch_measures PRIVATE bluedart::core)
  target_link_libraries(bluedart_test_pch_json PRIVATE nlohmann_json::nlohmann_json)
  bluedart_precompile_headers(bluedart_test_pch_core
    ${BLUEDART_PCH_STD} ${BLUEDART_PCH_EIGEN} ${BLUEDART_PCH_GTEST})
  bluedart_precompile_headers(bluedart_test_pch_measures
    ${BLUEDART_PCH_STD} ${BLUEDART_PCH_EIGEN} ${BLUEDART_PCH_GTEST})
  bluedart_precompile_headers(bluedart_test_pch_json
    ${BLUEDART_PCH_STD} ${BLUEDART_PCH_JSON} ${BLUEDART_PCH_GTEST})
endif()

# bluedart_add_test(NAME [MEASURES] SOURCES... LIBS...): one GoogleTest executable, discovered
# by CTest, compiled with the test options above and its group's precompiled header.
function(bluedart_add_test name)
  cmake_parse_arguments(ARG "MEASURES" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  bluedart_test_options(${name} ${ARG_MEASURES})
  set(json_used ${ARG_LIBS})
  list(FILTER json_used INCLUDE REGEX
    "^(nlohmann_json::nlohmann_json|bluedart::(proto|server|client|spectrum_wire))$")
  if(ARG_MEASURES)
    bluedart_precompile_headers(${name} REUSE_FROM bluedart_test_pch_measures)
  elseif(json_used)
    bluedart_precompile_headers(${name} REUSE_FROM bluedart_test_pch_json)
  else()
    bluedart_precompile_headers(${name} REUSE_FROM bluedart_test_pch_core)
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
