#include "bluedart/proto/options.h"

#include <algorithm>
#include <cctype>
#include <charconv>

#include <nlohmann/json.hpp>

#include "json_reader.h"

namespace bluedart::proto {
namespace {

std::string shown_value(std::string_view text) {
  std::string shown(text.substr(0, 40));
  if (text.size() > 40) shown += "...";
  return "'" + shown + "'";
}

Result<std::uint64_t> parse_uint(std::string_view name, std::string_view text, std::uint64_t min,
                                 std::uint64_t max) {
  std::uint64_t value = 0;
  const auto [end, status] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || status != std::errc() || end != text.data() + text.size()) {
    return make_error(error_code::kInvalidArgument, "parameter '" + std::string(name) +
                                                        "': expected a non-negative integer, got " +
                                                        shown_value(text));
  }
  if (value < min || value > max) {
    return make_error(error_code::kInvalidArgument,
                      "parameter '" + std::string(name) + "': must be in [" + std::to_string(min) +
                          ", " + std::to_string(max) + "], got " + std::string(text));
  }
  return value;
}

Result<bool> parse_bool(std::string_view name, std::string_view text) {
  if (text == "true" || text == "1") return true;
  if (text == "false" || text == "0") return false;
  return make_error(error_code::kInvalidArgument, "parameter '" + std::string(name) +
                                                      "': expected true, false, 1 or 0, got " +
                                                      shown_value(text));
}

std::string percent_encode(std::string_view text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (std::isalnum(byte) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += c;
    } else {
      out += '%';
      out += kHex[byte >> 4];
      out += kHex[byte & 15];
    }
  }
  return out;
}

}  // namespace

Result<std::string> canonical_attribute_list(std::string_view list) {
  constexpr std::string_view kAccepted =
      "accepted: auto, none, all, or a comma-separated list of face, uv, color, material";
  if (list == "auto" || list == "none") return std::string(list);
  if (list == "all") return std::string("face,uv,color,material");
  bool chosen[std::size(kAttributeItems)] = {};
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string_view item = list.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    const auto* found = std::find(std::begin(kAttributeItems), std::end(kAttributeItems), item);
    if (found == std::end(kAttributeItems)) {
      if (item == "auto" || item == "none" || item == "all") {
        return make_error(error_code::kInvalidArgument, "'" + std::string(item) +
                                                            "' stands alone, not in a list (" +
                                                            std::string(kAccepted) + ")");
      }
      return make_error(
          error_code::kInvalidArgument,
          (item.empty() ? std::string("empty item") : "unknown item " + shown_value(item)) +
              " in " + shown_value(list) + " (" + std::string(kAccepted) + ")");
    }
    bool& slot = chosen[found - std::begin(kAttributeItems)];
    if (slot) {
      return make_error(error_code::kInvalidArgument,
                        "item '" + std::string(item) + "' given twice in " + shown_value(list));
    }
    slot = true;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  std::string canonical;
  for (std::size_t i = 0; i < std::size(kAttributeItems); ++i) {
    if (!chosen[i]) continue;
    if (!canonical.empty()) canonical += ',';
    canonical += kAttributeItems[i];
  }
  return canonical;
}

std::vector<std::string> attribute_items(std::string_view canonical) {
  std::vector<std::string> items;
  if (canonical == "auto" || canonical == "none" || canonical.empty()) return items;
  std::size_t start = 0;
  while (start <= canonical.size()) {
    const std::size_t comma = canonical.find(',', start);
    items.emplace_back(canonical.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return items;
}

std::string_view to_string(OutputKind kind) {
  return kind == OutputKind::kMesh ? "mesh" : "points";
}

std::optional<OutputKind> output_kind_from_string(std::string_view text) {
  if (text == "points") return OutputKind::kPoints;
  if (text == "mesh") return OutputKind::kMesh;
  return std::nullopt;
}

namespace {

constexpr OutputFormat kAllFormats[] = {OutputFormat::kGlb,   OutputFormat::kPly,
                                        OutputFormat::kDraco, OutputFormat::kXyz,
                                        OutputFormat::kObj,   OutputFormat::kOff};

// "glb, ply, obj or off": the formats `kind` takes, for messages.
std::string format_names(OutputKind kind) {
  std::vector<std::string_view> names;
  for (const OutputFormat format : kAllFormats) {
    if (can_encode(kind, format)) names.push_back(to_string(format));
  }
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    text += i == 0 ? "" : (i + 1 == names.size() ? " or " : ", ");
    text += names[i];
  }
  return text;
}

constexpr std::string_view kAllFormatNames = "glb, ply, drc, xyz, obj or off";

}  // namespace

std::string_view to_string(OutputFormat format) {
  switch (format) {
    case OutputFormat::kGlb: return "glb";
    case OutputFormat::kPly: return "ply";
    case OutputFormat::kDraco: return "drc";
    case OutputFormat::kXyz: return "xyz";
    case OutputFormat::kObj: return "obj";
    case OutputFormat::kOff: return "off";
  }
  return "glb";
}

std::optional<OutputFormat> output_format_from_string(std::string_view text) {
  for (const OutputFormat format : kAllFormats) {
    if (text == to_string(format)) return format;
  }
  return std::nullopt;
}

std::optional<OutputFormat> point_format_from_string(std::string_view text) {
  const auto format = output_format_from_string(text);
  if (!format || !can_encode(OutputKind::kPoints, *format)) return std::nullopt;
  return format;
}

bool can_encode(OutputKind kind, OutputFormat format) {
  switch (format) {
    case OutputFormat::kGlb:
    case OutputFormat::kPly: return true;
    case OutputFormat::kDraco:
    case OutputFormat::kXyz: return kind == OutputKind::kPoints;
    case OutputFormat::kObj:
    case OutputFormat::kOff: return kind == OutputKind::kMesh;
  }
  return false;
}

std::string_view media_type(OutputFormat format) {
  switch (format) {
    case OutputFormat::kGlb: return "model/gltf-binary";
    case OutputFormat::kPly: return "application/x-ply";
    case OutputFormat::kDraco: return "application/x-draco";
    case OutputFormat::kXyz: return "text/plain";
    case OutputFormat::kObj: return "model/obj";
    case OutputFormat::kOff: return "application/x-off";
  }
  return "application/octet-stream";
}

Result<void> check_output_format(const SampleOptions& options) {
  if (can_encode(options.output, options.format)) return {};
  const bool is_mesh = options.output == OutputKind::kMesh;
  return make_error(error_code::kUnsupported,
                    "parameter 'format': '" + std::string(to_string(options.format)) + "' is a " +
                        (is_mesh ? "point-set" : "mesh") +
                        " format; output=" + std::string(to_string(options.output)) +
                        " is written as " + format_names(options.output));
}

const std::vector<std::string_view>& sample_option_names() {
  static const std::vector<std::string_view> kNames = {
      "samples",  "seed",       "features", "adaptive",    "exact",
      "unfolded", "fill",       "relax",    "spectrum",    "runs",
      "format",   "attributes", "output",   "flip_sweeps", "smoothing_iterations"};
  return kNames;
}

Result<void> validate(const SampleOptions& options) {
  if (options.samples < 1 || options.samples > kMaxSamples) {
    return make_error(error_code::kInvalidArgument, "field 'samples': must be in [1, " +
                                                        std::to_string(kMaxSamples) + "], got " +
                                                        std::to_string(options.samples));
  }
  if (options.relax < 0 || options.relax > kMaxRelaxSweeps) {
    return make_error(error_code::kInvalidArgument, "field 'relax': must be in [0, " +
                                                        std::to_string(kMaxRelaxSweeps) +
                                                        "], got " + std::to_string(options.relax));
  }
  if (options.runs < 1 || options.runs > kMaxRuns) {
    return make_error(error_code::kInvalidArgument, "field 'runs': must be in [1, " +
                                                        std::to_string(kMaxRuns) + "], got " +
                                                        std::to_string(options.runs));
  }
  if (auto canonical = canonical_attribute_list(options.attributes); !canonical) {
    return make_error(error_code::kInvalidArgument,
                      "field 'attributes': " + canonical.error().message);
  }
  if (options.flip_sweeps < 0 || options.flip_sweeps > kMaxFlipSweeps) {
    return make_error(error_code::kInvalidArgument, "field 'flip_sweeps': must be in [0, " +
                                                        std::to_string(kMaxFlipSweeps) + "], got " +
                                                        std::to_string(options.flip_sweeps));
  }
  if (options.smoothing_iterations < 0 || options.smoothing_iterations > kMaxSmoothingIterations) {
    return make_error(error_code::kInvalidArgument,
                      "field 'smoothing_iterations': must be in [0, " +
                          std::to_string(kMaxSmoothingIterations) + "], got " +
                          std::to_string(options.smoothing_iterations));
  }
  return {};
}

Result<SampleOptions> parse_sample_options(const QueryParams& query) {
  SampleOptions options;
  const auto& names = sample_option_names();
  for (auto it = query.begin(); it != query.end(); ++it) {
    const std::string& name = it->first;
    const std::string& value = it->second;
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string known;
      for (const auto known_name : names)
        known += (known.empty() ? "" : ", ") + std::string(known_name);
      return make_error(error_code::kInvalidArgument,
                        "parameter " + shown_value(name) + ": unknown (known: " + known + ")");
    }
    if (query.count(name) > 1) {
      return make_error(error_code::kInvalidArgument,
                        "parameter '" + name + "': given more than once");
    }
    if (name == "samples") {
      const auto parsed = parse_uint(name, value, 1, kMaxSamples);
      if (!parsed) return std::unexpected(parsed.error());
      options.samples = *parsed;
    } else if (name == "seed") {
      const auto parsed = parse_uint(name, value, 0, UINT64_MAX);
      if (!parsed) return std::unexpected(parsed.error());
      options.seed = *parsed;
    } else if (name == "relax") {
      const auto parsed = parse_uint(name, value, 0, kMaxRelaxSweeps);
      if (!parsed) return std::unexpected(parsed.error());
      options.relax = static_cast<int>(*parsed);
    } else if (name == "runs") {
      const auto parsed = parse_uint(name, value, 1, kMaxRuns);
      if (!parsed) return std::unexpected(parsed.error());
      options.runs = static_cast<int>(*parsed);
    } else if (name == "flip_sweeps") {
      const auto parsed = parse_uint(name, value, 0, kMaxFlipSweeps);
      if (!parsed) return std::unexpected(parsed.error());
      options.flip_sweeps = static_cast<int>(*parsed);
    } else if (name == "smoothing_iterations") {
      const auto parsed = parse_uint(name, value, 0, kMaxSmoothingIterations);
      if (!parsed) return std::unexpected(parsed.error());
      options.smoothing_iterations = static_cast<int>(*parsed);
    } else if (name == "format") {
      // Any result format here; whether it suits `output` is check_output_format's (422).
      const auto parsed = output_format_from_string(value);
      if (!parsed) {
        return make_error(error_code::kInvalidArgument, "parameter 'format': expected " +
                                                            std::string(kAllFormatNames) +
                                                            ", got " + shown_value(value));
      }
      options.format = *parsed;
    } else if (name == "output") {
      const auto parsed = output_kind_from_string(value);
      if (!parsed) {
        return make_error(error_code::kInvalidArgument,
                          "parameter 'output': expected points or mesh, got " + shown_value(value));
      }
      options.output = *parsed;
    } else if (name == "attributes") {
      auto canonical = canonical_attribute_list(value);
      if (!canonical) {
        return make_error(error_code::kInvalidArgument,
                          "parameter 'attributes': " + canonical.error().message);
      }
      options.attributes = std::move(*canonical);
    } else {
      const auto parsed = parse_bool(name, value);
      if (!parsed) return std::unexpected(parsed.error());
      if (name == "features") options.features = *parsed;
      if (name == "adaptive") options.adaptive = *parsed;
      if (name == "exact") options.exact = *parsed;
      if (name == "unfolded") options.unfolded = *parsed;
      if (name == "fill") options.fill = *parsed;
      if (name == "spectrum") options.spectrum = *parsed;
    }
  }
  return options;
}

std::vector<std::pair<std::string, std::string>> to_query(const SampleOptions& options) {
  const auto flag = [](bool value) { return std::string(value ? "true" : "false"); };
  std::vector<std::pair<std::string, std::string>> query = {
      {"samples", std::to_string(options.samples)},
      {"seed", std::to_string(options.seed)},
      {"features", flag(options.features)},
      {"adaptive", flag(options.adaptive)},
      {"exact", flag(options.exact)},
      {"unfolded", flag(options.unfolded)},
      {"fill", flag(options.fill)},
      {"relax", std::to_string(options.relax)},
      {"spectrum", flag(options.spectrum)},
      {"runs", std::to_string(options.runs)},
      {"format", std::string(to_string(options.format))},
  };
  // The default is left out, so that a client submits to servers older than the attribute
  // stage (which refuse unknown parameters) unless it asks for attributes.
  if (options.attributes != "auto") query.emplace_back("attributes", options.attributes);
  const SampleOptions defaults;
  if (options.output != defaults.output) {
    query.emplace_back("output", std::string(to_string(options.output)));
  }
  if (options.flip_sweeps != defaults.flip_sweeps) {
    query.emplace_back("flip_sweeps", std::to_string(options.flip_sweeps));
  }
  if (options.smoothing_iterations != defaults.smoothing_iterations) {
    query.emplace_back("smoothing_iterations", std::to_string(options.smoothing_iterations));
  }
  return query;
}

std::string to_query_string(const SampleOptions& options) {
  std::string text;
  for (const auto& [name, value] : to_query(options)) {
    if (!text.empty()) text += '&';
    text += percent_encode(name) + "=" + percent_encode(value);
  }
  return text;
}

nlohmann::json to_json(const SampleOptions& options) {
  return nlohmann::json{
      {"samples", options.samples},
      {"seed", options.seed},
      {"features", options.features},
      {"adaptive", options.adaptive},
      {"exact", options.exact},
      {"unfolded", options.unfolded},
      {"fill", options.fill},
      {"relax", options.relax},
      {"spectrum", options.spectrum},
      {"runs", options.runs},
      {"format", std::string(to_string(options.format))},
      {"attributes", options.attributes},
      {"output", std::string(to_string(options.output))},
      {"flip_sweeps", options.flip_sweeps},
      {"smoothing_iterations", options.smoothing_iterations},
  };
}

Result<SampleOptions> sample_options_from_json(const nlohmann::json& json, std::string_view path) {
  detail::ObjectReader reader(json, std::string(path));
  SampleOptions options;
  if (auto value = reader.get_uint("samples", false, 1, kMaxSamples)) options.samples = *value;
  if (auto value = reader.get_uint("seed", false)) options.seed = *value;
  if (auto value = reader.get_bool("features", false)) options.features = *value;
  if (auto value = reader.get_bool("adaptive", false)) options.adaptive = *value;
  if (auto value = reader.get_bool("exact", false)) options.exact = *value;
  if (auto value = reader.get_bool("unfolded", false)) options.unfolded = *value;
  if (auto value = reader.get_bool("fill", false)) options.fill = *value;
  if (auto value = reader.get_int("relax", false, 0, kMaxRelaxSweeps))
    options.relax = static_cast<int>(*value);
  if (auto value = reader.get_bool("spectrum", false)) options.spectrum = *value;
  if (auto value = reader.get_int("runs", false, 1, kMaxRuns))
    options.runs = static_cast<int>(*value);
  if (auto value = reader.get_string("format", false)) {
    if (const auto format = output_format_from_string(*value)) {
      options.format = *format;
    } else {
      reader.fail("format",
                  "expected one of " + std::string(kAllFormatNames) + ", got \"" + *value + "\"");
    }
  }
  // The remesh fields are absent in documents written before output=mesh: points then.
  if (auto value = reader.get_string("output", false)) {
    if (const auto kind = output_kind_from_string(*value)) {
      options.output = *kind;
    } else {
      reader.fail("output", "expected \"points\" or \"mesh\", got \"" + *value + "\"");
    }
  }
  if (auto value = reader.get_int("flip_sweeps", false, 0, kMaxFlipSweeps))
    options.flip_sweeps = static_cast<int>(*value);
  if (auto value = reader.get_int("smoothing_iterations", false, 0, kMaxSmoothingIterations))
    options.smoothing_iterations = static_cast<int>(*value);
  if (reader.ok() && !can_encode(options.output, options.format)) {
    reader.fail("format", "\"" + std::string(to_string(options.format)) +
                              "\" is not a format of output \"" +
                              std::string(to_string(options.output)) + "\"");
  }
  // Absent in documents written before the attribute stage: "auto" then.
  if (auto value = reader.get_string("attributes", false)) {
    if (auto canonical = canonical_attribute_list(*value)) {
      options.attributes = std::move(*canonical);
    } else {
      reader.fail("attributes", canonical.error().message);
    }
  }
  if (auto done = reader.finish(); !done) return std::unexpected(done.error());
  return options;
}

}  // namespace bluedart::proto
