# bluedart::server — the HTTP API, job queue, worker pool, limits and metrics; the only place
# core and proto meet. bluedart-server is a short main over it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)

# The spectrum's and the attribute stage's wire mappings, shared with the CLI (core + proto
# only, no HTTP).
add_library(bluedart_spectrum_wire STATIC src/spectrum_wire.cpp src/attribute_wire.cpp)
add_library(bluedart::spectrum_wire ALIAS bluedart_spectrum_wire)
target_include_directories(bluedart_spectrum_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(bluedart_spectrum_wire PUBLIC cxx_std_23)
target_compile_options(bluedart_spectrum_wire PRIVATE -Wall -Wextra)
target_link_libraries(bluedart_spectrum_wire PUBLIC bluedart::core bluedart::proto)
bluedart_precompile_headers(bluedart_spectrum_wire REUSE_FROM bluedart_proto)

# The page (server/page/src, bundled with three.js by esbuild) and proto/openapi.yaml as JSON,
# generated into one C++ source at build time (server/page/build.mjs; needs `npm ci` in
# server/page, which `make deps` runs), so the binary serves them with nothing read at run time.
find_program(NODE_EXECUTABLE NAMES node nodejs REQUIRED)
set(BLUEDART_EMBEDDED_FILES ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp)
add_custom_command(
  OUTPUT ${BLUEDART_EMBEDDED_FILES} ${CMAKE_CURRENT_BINARY_DIR}/openapi.json
  COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/page/build.mjs
          --openapi ${PROJECT_SOURCE_DIR}/proto/openapi.yaml
          --out ${BLUEDART_EMBEDDED_FILES} --depfile ${BLUEDART_EMBEDDED_FILES}.d
          --json-out ${CMAKE_CURRENT_BINARY_DIR}/openapi.json
  DEPENDS page/build.mjs page/package-lock.json page/src/index.html page/src/app.css
          page/src/app.js ${PROJECT_SOURCE_DIR}/proto/openapi.yaml
  DEPFILE ${BLUEDART_EMBEDDED_FILES}.d
  COMMENT "Bundling the page and converting proto/openapi.yaml (server/page/build.mjs)"
  VERBATIM)

add_library(bluedart_server
  src/auth.cpp
  src/config.cpp
  src/connection_guard.cpp
  src/core_engine.cpp
  src/embedded_store.cpp
  src/engine.cpp
  src/job_memory.cpp
  src/job_requests.cpp
  src/job_store.cpp
  src/metrics.cpp
  src/page_assets.cpp
  ${BLUEDART_EMBEDDED_FILES}
  src/run.cpp
  src/service.cpp
  src/translate.cpp
  src/redis/output_codec.cpp
  src/redis/redis_connection.cpp
  src/redis/redis_store.cpp
  src/redis/redis_url.cpp
  src/redis/redis_worker.cpp
)
add_library(bluedart::server ALIAS bluedart_server)
target_include_directories(bluedart_server
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(bluedart_server PUBLIC cxx_std_23)
target_compile_options(bluedart_server PRIVATE -Wall -Wextra)
target_link_libraries(bluedart_server
  PUBLIC bluedart::core bluedart::proto bluedart::spectrum_wire
  PRIVATE PkgConfig::HTTPLIB PkgConfig::HIREDIS Threads::Threads)
# Its own precompiled header: hiredis's flags define _FILE_OFFSET_BITS, which the standard
# headers read.
bluedart_precompile_headers(bluedart_server ${BLUEDART_PCH_STD} ${BLUEDART_PCH_JSON})

add_executable(bluedart-server src/main.cpp)
target_compile_definitions(bluedart-server PRIVATE BLUEDART_VERSION="${PROJECT_VERSION}")
target_link_libraries(bluedart-server PRIVATE bluedart::server PkgConfig::HTTPLIB)
bluedart_precompile_headers(bluedart-server REUSE_FROM bluedart_proto)
install(TARGETS bluedart-server RUNTIME DESTINATION bin)
