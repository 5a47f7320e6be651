# bluedart::server — the HTTP API, job queue, worker pool, limits and metrics; the only place
# core and proto meet. bluedart-server is a short main over it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)

# The spectrum's wire mapping, shared with the CLI (core + proto only, no HTTP).
add_library(bluedart_spectrum_wire STATIC src/spectrum_wire.cpp)
add_library(bluedart::spectrum_wire ALIAS bluedart_spectrum_wire)
target_include_directories(bluedart_spectrum_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(bluedart_spectrum_wire PUBLIC cxx_std_23)
target_compile_options(bluedart_spectrum_wire PRIVATE -Wall -Wextra)
target_link_libraries(bluedart_spectrum_wire PUBLIC bluedart::core bluedart::proto)

add_library(bluedart_server
  src/auth.cpp
  src/config.cpp
  src/core_engine.cpp
  src/embedded_store.cpp
  src/engine.cpp
  src/job_store.cpp
  src/metrics.cpp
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

add_executable(bluedart-server src/main.cpp)
target_compile_definitions(bluedart-server PRIVATE BLUEDART_VERSION="${PROJECT_VERSION}")
target_link_libraries(bluedart-server PRIVATE bluedart::server PkgConfig::HTTPLIB)
install(TARGETS bluedart-server RUNTIME DESTINATION bin)
