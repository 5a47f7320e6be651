find_package(nlohmann_json 3 REQUIRED)
bluedart_add_test(cli_messages_test SOURCES cli_messages_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_messages_test PRIVATE BLUEDART_CLI_BINARY="$<TARGET_FILE:bluedart>")
add_dependencies(cli_messages_test bluedart)
