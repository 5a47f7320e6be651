# Tests on node (npm packages pinned by package-lock.json, installed by `make deps`):
#   openapi_lint        redocly lint of proto/openapi.yaml (recommended rules, no telemetry)
#   openapi_answers     every answer the service tests received against the document (ajv)
#   page_browser_test   the page in Debian's chromium via puppeteer-core
set(WEB ${CMAKE_CURRENT_SOURCE_DIR})
if(NOT EXISTS ${WEB}/node_modules/.package-lock.json)
  message(WARNING "tests/web/node_modules is missing: run 'make deps' (npm ci --prefix tests/web)")
endif()

add_test(NAME openapi_lint
  COMMAND ${NODE_EXECUTABLE} ${WEB}/node_modules/@redocly/cli/bin/cli.js lint
          --config ${WEB}/redocly.yaml ${PROJECT_SOURCE_DIR}/proto/openapi.yaml)
set_tests_properties(openapi_lint PROPERTIES TIMEOUT 120
  ENVIRONMENT "REDOCLY_TELEMETRY=off;REDOCLY_SUPPRESS_UPDATE_NOTICE=true;CI=true")

# The answer log: emptied first, filled by the service suites (FIXTURES_SETUP answer_log,
# tests/CMakeLists.txt), then checked.
add_test(NAME openapi_answer_log_reset COMMAND ${CMAKE_COMMAND} -E rm -rf ${BLUEDART_ANSWER_LOG_DIR})
set_tests_properties(openapi_answer_log_reset PROPERTIES FIXTURES_SETUP answer_log_reset)
add_test(NAME openapi_answers
  COMMAND ${NODE_EXECUTABLE} ${WEB}/check_answers.mjs
          --openapi ${PROJECT_BINARY_DIR}/server/openapi.json --log ${BLUEDART_ANSWER_LOG_DIR})
set_tests_properties(openapi_answers PROPERTIES TIMEOUT 120 FIXTURES_REQUIRED "answer_log_reset;answer_log")

add_test(NAME page_browser_test
  COMMAND ${NODE_EXECUTABLE} ${WEB}/page_test.mjs --server $<TARGET_FILE:bluedart-server>
          --validator ${PROJECT_SOURCE_DIR}/tests/gltf_validator --out ${CMAKE_CURRENT_BINARY_DIR}
          --shared ${BLUEDART_SHARED_DATA_DIR})
set_tests_properties(page_browser_test PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
