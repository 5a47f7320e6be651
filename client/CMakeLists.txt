# The bluedart CLI (local mode; the remote client library arrives with the service).
find_package(nlohmann_json 3 REQUIRED)

add_library(bluedart_cli_support STATIC
  src/cli.cpp
  src/report_json.cpp
)
target_include_directories(bluedart_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(bluedart_cli_support
  PUBLIC bluedart::core bluedart::proto bluedart::spectrum_wire nlohmann_json::nlohmann_json)
target_compile_options(bluedart_cli_support PRIVATE -Wall -Wextra)
bluedart_precompile_headers(bluedart_cli_support REUSE_FROM bluedart_proto)

# bluedart::client — C++ client library of the sampling API (proto + cpp-httplib, no core).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(bluedart_client
  src/client.cpp
)
add_library(bluedart::client ALIAS bluedart_client)
target_include_directories(bluedart_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(bluedart_client PUBLIC cxx_std_23)
target_compile_options(bluedart_client PRIVATE -Wall -Wextra)
target_link_libraries(bluedart_client PUBLIC bluedart::proto PRIVATE PkgConfig::HTTPLIB)
bluedart_precompile_headers(bluedart_client REUSE_FROM bluedart_proto)

add_executable(bluedart
  src/main.cpp
  src/cmd_sample.cpp
  src/cmd_remesh.cpp
  src/sampling_flags.cpp
  src/cmd_analyze.cpp
  src/cmd_remote.cpp
)
target_compile_definitions(bluedart PRIVATE BLUEDART_VERSION="${PROJECT_VERSION}")
target_link_libraries(bluedart PRIVATE bluedart_cli_support bluedart::client)
target_compile_options(bluedart PRIVATE -Wall -Wextra)
bluedart_precompile_headers(bluedart REUSE_FROM bluedart_proto)
install(TARGETS bluedart RUNTIME DESTINATION bin)
