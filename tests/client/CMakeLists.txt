find_package(nlohmann_json 3 REQUIRED)
bluedart_add_test(cli_messages_test SOURCES cli_messages_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_messages_test PRIVATE BLUEDART_CLI_BINARY="$<TARGET_FILE:bluedart>")
add_dependencies(cli_messages_test bluedart)
bluedart_add_test(cli_attributes_test SOURCES cli_attributes_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_attributes_test PRIVATE BLUEDART_CLI_BINARY="$<TARGET_FILE:bluedart>")
add_dependencies(cli_attributes_test bluedart)
target_compile_features(cli_attributes_test PRIVATE cxx_std_23)
# `bluedart remesh` (issue 22): every output format, the validator, shared and textured inputs.
bluedart_add_test(cli_remesh_test SOURCES cli_remesh_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_remesh_test PRIVATE BLUEDART_CLI_BINARY="$<TARGET_FILE:bluedart>")
add_dependencies(cli_remesh_test bluedart)
target_compile_features(cli_remesh_test PRIVATE cxx_std_23)
# --max-memory (issue 19): the refusal, the same bytes under a generous budget, bad values.
bluedart_add_test(cli_memory_test SOURCES cli_memory_test.cpp)
target_compile_definitions(cli_memory_test PRIVATE BLUEDART_CLI_BINARY="$<TARGET_FILE:bluedart>")
add_dependencies(cli_memory_test bluedart)
