find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The settings, and the per-job memory budget's derivation (issue 19; memory_config_test.cpp).
bluedart_add_test(server_config_test SOURCES config_test.cpp memory_config_test.cpp
  LIBS bluedart::server bluedart::core)
bluedart_add_test(server_service_test SOURCES service_test.cpp
  LIBS bluedart::server bluedart::client PkgConfig::HTTPLIB
  PROPERTIES ${BLUEDART_ANSWER_LOG_PROPERTIES})
find_package(draco REQUIRED)  # the end-to-end test encodes its own crafted Draco upload
bluedart_add_test(server_end_to_end_test SOURCES end_to_end_test.cpp
  LIBS bluedart::server bluedart::client draco::draco_static
  PROPERTIES ${BLUEDART_ANSWER_LOG_PROPERTIES})
bluedart_add_test(server_process_test SOURCES drain_process_test.cpp
  LIBS bluedart::client bluedart::core PROPERTIES ${BLUEDART_ANSWER_LOG_PROPERTIES})
target_compile_definitions(server_process_test PRIVATE
  BLUEDART_SERVER_BINARY="$<TARGET_FILE:bluedart-server>"
  BLUEDART_CLI_BINARY="$<TARGET_FILE:bluedart>")
add_dependencies(server_process_test bluedart-server bluedart)
bluedart_add_test(server_openapi_doc_test SOURCES openapi_doc_test.cpp
  LIBS bluedart::server bluedart::client PkgConfig::HTTPLIB
  PROPERTIES ${BLUEDART_ANSWER_LOG_PROPERTIES})
bluedart_add_test(server_spectrum_wire_test SOURCES spectrum_wire_test.cpp LIBS bluedart::spectrum_wire)
# The Redis store against a real redis-server the test starts (scripts/install-deps.sh installs it).
bluedart_add_test(server_redis_test SOURCES redis_scale_test.cpp
  LIBS bluedart::server bluedart::client bluedart::core
  PROPERTIES ${BLUEDART_ANSWER_LOG_PROPERTIES})
target_compile_definitions(server_redis_test PRIVATE
  BLUEDART_SERVER_BINARY="$<TARGET_FILE:bluedart-server>"
  BLUEDART_API_DOC="${PROJECT_SOURCE_DIR}/proto/openapi.yaml")
add_dependencies(server_redis_test bluedart-server)
bluedart_add_test(server_auth_test SOURCES auth_test.cpp
  LIBS bluedart::server bluedart::client PkgConfig::HTTPLIB
  PROPERTIES ${BLUEDART_ANSWER_LOG_PROPERTIES})
target_include_directories(server_auth_test PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
target_compile_definitions(server_auth_test PRIVATE
  BLUEDART_SERVER_BINARY="$<TARGET_FILE:bluedart-server>"
  BLUEDART_CLI_BINARY="$<TARGET_FILE:bluedart>")
add_dependencies(server_auth_test bluedart-server bluedart)
bluedart_add_test(server_output_codec_test SOURCES output_codec_test.cpp LIBS bluedart::server)
target_include_directories(server_output_codec_test PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
bluedart_add_test(server_connection_guard_test SOURCES connection_guard_test.cpp
  LIBS bluedart::server bluedart::client PkgConfig::HTTPLIB)
target_compile_definitions(server_connection_guard_test PRIVATE
  BLUEDART_SERVER_BINARY="$<TARGET_FILE:bluedart-server>")
add_dependencies(server_connection_guard_test bluedart-server)
bluedart_add_test(server_front_proxy_test SOURCES front_proxy_test.cpp
  LIBS bluedart::server bluedart::client)
bluedart_add_test(server_cancel_subdivision_test SOURCES cancel_subdivision_test.cpp
  LIBS bluedart::server bluedart::client)
# Tenants (issue 18) in both stores; the Redis variants against a real redis-server.
bluedart_add_test(server_tenants_test SOURCES tenants_test.cpp
  LIBS bluedart::server bluedart::client PkgConfig::HTTPLIB
  PROPERTIES ${BLUEDART_ANSWER_LOG_PROPERTIES})
target_include_directories(server_tenants_test PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
# The attribute stage through the service (issue 21): a textured glTF the test builds, the
# `attributes` option in every output format, its errors, the embedded and the Redis stores.
bluedart_add_test(server_attributes_test SOURCES attributes_test.cpp
  LIBS bluedart::server bluedart::client bluedart::core
  PROPERTIES ${BLUEDART_ANSWER_LOG_PROPERTIES})
# output=mesh (issue 22) with the real engine: GET .../mesh in every format, the remesh
# report, format and option errors, attributes on the vertices, the Redis store.
bluedart_add_test(server_remesh_api_test SOURCES remesh_api_test.cpp
  LIBS bluedart::server bluedart::client bluedart::core PkgConfig::HTTPLIB
  PROPERTIES ${BLUEDART_ANSWER_LOG_PROPERTIES})
target_compile_definitions(server_remesh_api_test PRIVATE
  BLUEDART_CLI_BINARY="$<TARGET_FILE:bluedart>")
add_dependencies(server_remesh_api_test bluedart)
# The per-job memory budget (issue 19): 422 at submission in both stores, a Redis worker's own.
bluedart_add_test(server_job_memory_test SOURCES job_memory_test.cpp
  LIBS bluedart::server bluedart::client bluedart::core
  PROPERTIES ${BLUEDART_ANSWER_LOG_PROPERTIES})
