#pragma once
// An environment for parse_command in the settings tests: the variables of `values`, nothing
// else.

#include <map>
#include <optional>
#include <string>
#include <utility>

#include "bluedart/server/config.h"

namespace bluedart::server::testing {

inline EnvLookup env_of(std::map<std::string, std::string> values) {
  return [values = std::move(values)](const std::string& name) -> std::optional<std::string> {
    const auto it = values.find(name);
    if (it == values.end()) return std::nullopt;
    return it->second;
  };
}

}  // namespace bluedart::server::testing
