# The bluedart CLI (local mode; the remote client library arrives with the service).
find_package(nlohmann_json 3 REQUIRED)

add_library(bluedart_cli_support STATIC
  src/cli.cpp
  src/report_json.cpp
)
target_include_directories(bluedart_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(bluedart_cli_support PUBLIC bluedart::core nlohmann_json::nlohmann_json)
target_compile_options(bluedart_cli_support PRIVATE -Wall -Wextra)

add_executable(bluedart
  src/main.cpp
  src/cmd_sample.cpp
)
target_compile_definitions(bluedart PRIVATE BLUEDART_VERSION="${PROJECT_VERSION}")
target_link_libraries(bluedart PRIVATE bluedart_cli_support)
target_compile_options(bluedart PRIVATE -Wall -Wextra)
