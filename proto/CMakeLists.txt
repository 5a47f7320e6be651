# bluedart::proto — the wire contract: options, job status, results, spectrum and errors as C++
# types with JSON mapping and validation. Knows nothing of geometry (no core dependency).
find_package(nlohmann_json 3.10 REQUIRED)

add_library(bluedart_proto
  src/error.cpp
  src/json_reader.cpp
  src/options.cpp
  src/job.cpp
  src/spectrum.cpp
  src/utf8.cpp
)
add_library(bluedart::proto ALIAS bluedart_proto)
target_include_directories(bluedart_proto
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(bluedart_proto PUBLIC cxx_std_23)
target_compile_options(bluedart_proto PRIVATE -Wall -Wextra)
target_link_libraries(bluedart_proto PUBLIC nlohmann_json::nlohmann_json)
# The JSON-heavy libraries and programs (proto, server, client, the CLI) reuse this one.
bluedart_precompile_headers(bluedart_proto ${BLUEDART_PCH_STD} ${BLUEDART_PCH_JSON})
