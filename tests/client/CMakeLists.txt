find_package(nlohmann_json 3 REQUIRED)

# A test that runs the bluedart binary (tests/support/cli_run.h): built after it, told its path.
function(bluedart_add_cli_test name)
  bluedart_add_test(${name} SOURCES ${name}.cpp LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE BLUEDART_CLI_BINARY="$<TARGET_FILE:bluedart>")
  add_dependencies(${name} bluedart)
  target_compile_features(${name} PRIVATE cxx_std_23)
endfunction()

# Messages: ill-formed UTF-8 in inputs and arguments still gives valid UTF-8 on stderr.
bluedart_add_cli_test(cli_messages_test)
# --attributes: what is written by default, none, a list, bad names.
bluedart_add_cli_test(cli_attributes_test)
# `bluedart remesh` (issue 22): every output format, the validator, shared and textured inputs.
bluedart_add_cli_test(cli_remesh_test)
# --max-memory (issue 19): the refusal, the same bytes under a generous budget, bad values.
bluedart_add_cli_test(cli_memory_test)
