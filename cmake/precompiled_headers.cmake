# Precompiled headers (BLUEDART_PRECOMPILE_HEADERS, on by default): the system headers most units
# of a group include, parsed once per group instead of once per unit. GCC uses a precompiled
# header only for units compiled with the same flags (an -O that differs can even crash it, so
# each group is one set of flags: see the callers), and -Winvalid-pch reports a unit that falls
# back to parsing the headers. Turn the option off to check that every file includes what it
# uses. Sets of headers, by what the group has on its include path:
set(BLUEDART_PCH_STD
  <algorithm> <array> <atomic> <chrono> <cmath> <cstddef> <cstdint> <cstdio> <cstdlib> <cstring>
  <expected> <filesystem> <fstream> <functional> <limits> <map> <memory> <mutex> <numbers>
  <numeric> <optional> <set> <span> <sstream> <string> <string_view> <thread> <unordered_map>
  <utility> <vector>)
set(BLUEDART_PCH_EIGEN <Eigen/Core> <Eigen/Geometry>)
set(BLUEDART_PCH_JSON <nlohmann/json.hpp>)
set(BLUEDART_PCH_GTEST <gtest/gtest.h>)

# bluedart_precompile_headers(TARGET HEADERS...): TARGET precompiles HEADERS for itself.
# bluedart_precompile_headers(TARGET REUSE_FROM HOST): TARGET uses HOST's (same flags as HOST).
function(bluedart_precompile_headers target)
  if(NOT BLUEDART_PRECOMPILE_HEADERS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "REUSE_FROM" "" ${ARGN})
  if(ARG_REUSE_FROM)
    target_precompile_headers(${target} REUSE_FROM ${ARG_REUSE_FROM})
  else()
    target_precompile_headers(${target} PRIVATE ${ARG_UNPARSED_ARGUMENTS})
  endif()
  target_compile_options(${target} PRIVATE -Winvalid-pch)
endfunction()
