#include "sampling_flags.h"

#include <nlohmann/json.hpp>

#include "bluedart/core/memory_estimate.h"
#include "bluedart/server/attribute_wire.h"
#include "commands.h"

namespace bluedart::cli {

const char* const kSamplingFlagsHelp =
    "  --attributes LIST    what each sample carries besides position, normal, class and\n"
    "                       radius: 'auto' (default: what the input has), 'none' (no more),\n"
    "                       'all', or a comma-separated list of face (source triangle and\n"
    "                       barycentrics), uv (TEXCOORD_0), color (base colour: factor x\n"
    "                       texture x vertex colour), material (index); asking for one the\n"
    "                       input lacks is an error\n"
    "  --max-image-pixels P textures whose header claims more pixels are not decoded (their\n"
    "                       material falls back to its factor; default 67108864)\n"
    "  --seed S             random seed (default 1); same seed, same output\n"
    "  --exact              exactly N (default: within --tolerance)\n"
    "  --tolerance F        allowed relative count error (default 0.01)\n"
    "  --uniform            one radius everywhere (no curvature-aware radius, eq. 4)\n"
    "  --no-features        do not classify corners and sharp features\n"
    "  --domain D           sampling domain: 'refined' (default: longest-edge bisection\n"
    "                       to R_min/F, then intrinsic Delaunay flips; independent of\n"
    "                       the input's triangles) or 'levels' (the paper's uniform\n"
    "                       midpoint levels, which inherit the input's triangles)\n"
    "  --dither F           shift new M_sub vertices randomly along their edge by up to\n"
    "                       F of its length (default 0.1; range [0, 0.5))\n"
    "  --no-dither          plain midpoints (same as --dither 0)\n"
    "  --plain-edges        geodesics on M_sub's edges only (default: also the unfolded\n"
    "                       edge across each pair of triangles, near-exact distances)\n"
    "  --unfolded-edges     the default; kept for scripts\n"
    "  --no-chord-test      accept by graph distance alone (default: a kept sample nearer\n"
    "                       than R(s) + R(c) in a straight line also rejects a candidate)\n"
    "  --no-fill            do not fill the gaps between M_sub's vertices (default, refined\n"
    "                       domain: after each pass, points inside faces whose chords clear\n"
    "                       every disk become samples; denser packing, higher rho)\n"
    "  --relax K            K farthest-point relaxation sweeps after dart throwing (default\n"
    "                       0; range [0, 20]): samples move within half their radius, along\n"
    "                       their class, away from their nearest disks (the gap fill's\n"
    "                       samples stay); lifts the mean nearest-neighbour distance\n"
    "  --max-vertices V     vertex budget of M_sub (default 100000000)\n"
    "  --max-memory SIZE    memory budget of the job: bytes, or with a k, M, G or T suffix\n"
    "                       (binary: 512M, 2G); a job whose estimated peak is above it is\n"
    "                       refused before it starts (exit 2; default: this machine's\n"
    "                       memory, or its cgroup's limit; 0: no budget)\n"
    "  --threads N          worker threads (default 0: every core; range [0, 1024]);\n"
    "                       the output is the same bytes for any N\n"
    "  --edges-per-radius F no M_sub edge longer than R_min / F (default 1.25; 'levels':\n"
    "                       until R_min spans F mean edges, default 1.5); 0: the area\n"
    "                       rule only\n"
    "  --resolution R       tessellation of builtin shapes (default 24)\n";

core::SampleOptions default_sampling_options() {
  core::SampleOptions options;
  options.max_memory_bytes = core::machine_memory_bytes();
  return options;
}

std::string with_limit_flag(const core::Error& error) {
  if (error.code != core::ErrorCode::kLimitExceeded) return error.message;
  if (error.message.find("max_memory_bytes") != std::string::npos) {
    return error.message + " (--max-memory; the default is this machine's memory)";
  }
  if (error.message.find("domain.max_vertices") != std::string::npos) {
    return error.message + " (--max-vertices)";
  }
  return error.message;
}

std::optional<std::size_t> parse_memory_size(std::string_view text) {
  std::size_t digits = 0;
  while (digits < text.size() && text[digits] >= '0' && text[digits] <= '9') ++digits;
  if (digits == 0 || digits > 19) return std::nullopt;
  unsigned long long value = 0;
  for (std::size_t k = 0; k < digits; ++k) value = value * 10 + (text[k] - '0');
  const std::string_view suffix = text.substr(digits);
  unsigned shift = 0;
  if (suffix == "k" || suffix == "K") {
    shift = 10;
  } else if (suffix == "m" || suffix == "M") {
    shift = 20;
  } else if (suffix == "g" || suffix == "G") {
    shift = 30;
  } else if (suffix == "t" || suffix == "T") {
    shift = 40;
  } else if (!suffix.empty()) {
    return std::nullopt;
  }
  if (value > (~0ULL >> shift)) return std::nullopt;
  return static_cast<std::size_t>(value << shift);
}

FlagParse parse_sampling_flag(const Args& args, std::size_t& i, std::string_view count_name,
                              SamplingFlags& flags) {
  const std::string& arg = args[i];
  core::SampleOptions& options = flags.options;
  auto value = [&]() -> std::optional<std::string> {
    if (i + 1 >= args.size()) {
      print_error(arg + " needs a value");
      return std::nullopt;
    }
    return args[++i];
  };
  // A flag with a value: `apply` stores it, false when it printed why it is bad.
  const auto with_value = [&](auto apply) {
    auto text = value();
    if (!text) return FlagParse::kBad;
    return apply(*text) ? FlagParse::kTaken : FlagParse::kBad;
  };
  // A count in [low, high]; out of range prints "FLAG must be in [low, high]WHAT, got TEXT".
  const auto count_in = [&](const std::string& text, unsigned long long low,
                            unsigned long long high,
                            const char* what) -> std::optional<unsigned long long> {
    auto count = parse_count(arg, text);
    if (!count) return std::nullopt;
    if (*count < low || *count > high) {
      print_error(arg + " must be in [" + std::to_string(low) + ", " + std::to_string(high) + "]" +
                  what + ", got " + text);
      return std::nullopt;
    }
    return count;
  };

  if (arg == "-n" || arg == count_name) {
    return with_value([&](const std::string& text) {
      flags.count = parse_count(arg, text);
      return flags.count.has_value();
    });
  }
  if (arg == "--attributes") {
    return with_value([&](const std::string& text) {
      auto request = core::parse_attribute_list(text);
      if (!request) {
        std::string_view why = request.error().message;
        if (why.starts_with("attributes: "))
          why.remove_prefix(std::string_view("attributes: ").size());
        print_error("--attributes: " + std::string(why));
        return false;
      }
      flags.attributes = *request;
      return true;
    });
  }
  if (arg == "--max-image-pixels") {
    return with_value([&](const std::string& text) {
      auto pixels = count_in(text, 1, std::size_t{1} << 30, " pixels");
      if (pixels) flags.max_image_pixels = static_cast<std::size_t>(*pixels);
      return pixels.has_value();
    });
  }
  if (arg == "--seed") {
    return with_value([&](const std::string& text) {
      auto seed = parse_count(arg, text);
      if (seed) options.seed = *seed;
      return seed.has_value();
    });
  }
  if (arg == "--tolerance") {
    return with_value([&](const std::string& text) {
      auto tolerance = parse_number(arg, text);
      if (tolerance) options.count_tolerance = *tolerance;
      return tolerance.has_value();
    });
  }
  if (arg == "--max-vertices") {
    return with_value([&](const std::string& text) {
      auto budget = parse_count(arg, text);
      if (budget) options.domain.max_vertices = *budget;
      return budget.has_value();
    });
  }
  if (arg == "--max-memory") {
    return with_value([&](const std::string& text) {
      auto bytes = parse_memory_size(text);
      if (!bytes) {
        print_error(
            "--max-memory expects a byte count, optionally with a k, M, G or T suffix "
            "(512M, 2G, 1073741824), got '" +
            text + "'");
        return false;
      }
      options.max_memory_bytes = *bytes;
      return true;
    });
  }
  if (arg == "--threads") {
    return with_value([&](const std::string& text) {
      auto threads = count_in(text, 0, 1024, "");
      if (threads) options.threads = static_cast<unsigned>(*threads);
      return threads.has_value();
    });
  }
  if (arg == "--edges-per-radius") {
    return with_value([&](const std::string& text) {
      auto edges = parse_number(arg, text);
      if (edges) options.domain.radius_in_edges = *edges;
      return edges.has_value();
    });
  }
  if (arg == "--relax") {
    return with_value([&](const std::string& text) {
      auto sweeps = count_in(text, 0, 20, " sweeps");
      if (sweeps) options.relax_sweeps = static_cast<int>(*sweeps);
      return sweeps.has_value();
    });
  }
  if (arg == "--resolution") {
    return with_value([&](const std::string& text) {
      auto resolution = count_in(text, 1, 512, "");
      if (resolution) flags.resolution = static_cast<int>(*resolution);
      return resolution.has_value();
    });
  }
  if (arg == "--dither") {
    return with_value([&](const std::string& text) {
      auto amount = parse_number(arg, text);
      if (!amount) return false;
      if (!(*amount >= 0 && *amount < 0.5)) {
        print_error("--dither expects a fraction of the edge in [0, 0.5), got " + text);
        return false;
      }
      options.domain.dithered = *amount > 0;
      options.domain.dither_amount = *amount;
      return true;
    });
  }
  if (arg == "--domain") {
    return with_value([&](const std::string& text) {
      if (text == "refined") {
        options.domain.kind = core::DomainKind::kRefined;
      } else if (text == "levels") {
        options.domain.kind = core::DomainKind::kSubdivisionLevels;
      } else {
        print_error("--domain expects 'refined' or 'levels', got '" + text + "'");
        return false;
      }
      return true;
    });
  }
  if (arg == "--exact") {
    options.exact_count = true;
  } else if (arg == "--uniform") {
    options.use_adaptive_radius = false;
  } else if (arg == "--no-features") {
    options.use_features = false;
  } else if (arg == "--no-dither") {
    options.domain.dithered = false;
  } else if (arg == "--unfolded-edges") {
    options.domain.unfolded_edges = true;
  } else if (arg == "--plain-edges") {
    options.domain.unfolded_edges = false;
  } else if (arg == "--no-fill") {
    options.fill_gaps = false;
  } else if (arg == "--no-chord-test") {
    options.chord_test = false;
  } else {
    return FlagParse::kNotSampling;
  }
  return FlagParse::kTaken;
}

bool take_input_argument(const std::string& arg, std::string_view command, std::string& input) {
  if (!arg.empty() && arg[0] == '-') {
    print_error("unknown option '" + arg + "' (see 'bluedart " + std::string(command) +
                " --help')");
    return false;
  }
  if (!input.empty()) {
    print_error("unexpected argument '" + arg + "': only one INPUT is taken");
    return false;
  }
  input = arg;
  return true;
}

core::Result<core::io::LoadedMesh> load_sampling_input(const std::string& input,
                                                       const SamplingFlags& flags) {
  // Images are decoded only when an attribute may need them.
  const bool read_attributes =
      flags.attributes.automatic || flags.attributes.selection != core::AttributeSelection::none();
  return load_input(input, flags.resolution, read_attributes, flags.max_image_pixels,
                    flags.options.threads);
}

core::Result<core::AttributeReport> transfer_sample_attributes(const core::io::LoadedMesh& loaded,
                                                               const SamplingFlags& flags,
                                                               core::PointSet& points) {
  auto transferred =
      core::transfer_attributes(loaded.mesh, loaded.attributes, flags.attributes, points);
  if (!transferred) return transferred;
  for (const std::string& warning : transferred->warnings) print_error("warning: " + warning);
  return transferred;
}

core::io::Metadata sampling_metadata(const SamplingFlags& flags, const core::SampleReport& report,
                                     const core::AttributeReport& attributes,
                                     const core::io::LoadedMesh& loaded) {
  core::io::Metadata metadata;
  metadata["generator"] = "\"bluedart " BLUEDART_VERSION "\"";
  metadata["requested_count"] = std::to_string(flags.options.target_count);
  metadata["seed"] = std::to_string(flags.options.seed);
  metadata["features"] = flags.options.use_features ? "true" : "false";
  metadata["adaptive"] = flags.options.use_adaptive_radius ? "true" : "false";
  metadata["min_radius"] = nlohmann::json(report.min_radius).dump();
  metadata.merge(server::attribute_metadata(attributes, loaded.attributes));
  return metadata;
}

}  // namespace bluedart::cli
