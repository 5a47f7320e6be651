// `bluedart sample`: local sampling of a mesh file or a built-in shape.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "bluedart/proto/error.h"
#include "bluedart/server/attribute_wire.h"
#include "commands.h"
#include "report_json.h"

namespace bluedart::cli {
namespace {

constexpr const char* kSampleHelp =
    "usage: bluedart sample INPUT -n N -o OUT.ply [options]\n"
    "\n"
    "Resamples the surface of INPUT into N blue-noise points, keeping sharp features.\n"
    "INPUT is a mesh file (OBJ, PLY, OFF, glTF/GLB, Draco .drc; the format is read from the\n"
    "bytes) or builtin:NAME (see 'bluedart shapes').\n"
    "OUT is written by extension: .ply (x y z nx ny nz class radius), .glb, .drc, .xyz.\n"
    "\n"
    "options:\n"
    "  -n, --samples N      number of samples wanted (required; 1..10000000)\n"
    "  -o, --output PATH    output file (required)\n"
    "  --attributes LIST    what each sample carries besides position, normal, class and\n"
    "                       radius: 'auto' (default: what the input has), 'none' (no more),\n"
    "                       'all', or a comma-separated list of face (source triangle and\n"
    "                       barycentrics), uv (TEXCOORD_0), color (base colour: factor x\n"
    "                       texture x vertex colour), material (index); asking for one the\n"
    "                       input lacks is an error. Not written to .xyz\n"
    "  --seed S             random seed (default 1); same seed, same output\n"
    "  --exact              return exactly N samples (default: within --tolerance)\n"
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
    "  --max-vertices V     vertex budget of M_sub (default 6000000)\n"
    "  --threads N          worker threads (default 0: every core; range [0, 1024]);\n"
    "                       the output is the same bytes for any N\n"
    "  --edges-per-radius F no M_sub edge longer than R_min / F (default 1.25; 'levels':\n"
    "                       until R_min spans F mean edges, default 1.5); 0: the area\n"
    "                       rule only\n"
    "  --resolution R       tessellation of builtin shapes (default 24)\n"
    "  --json               print the run report as one JSON object on stdout\n"
    "  --spectrum K         also sample K runs (seeds S..S+K-1) and analyze them, averaged\n"
    "  --svg OUT.svg        with --spectrum: the power spectrum, RAPS and anisotropy plot\n"
    "  --spectrum-json OUT  with --spectrum: the spectrum report as JSON ('-' for stdout)\n"
    "  -h, --help           this text\n"
    "\n"
    "Progress goes to stderr when it is a terminal.\n"
    "exit codes: 0 ok, 1 usage, 2 bad input, 4 cannot write output\n";

struct SampleCommand {
  std::string input;
  std::string output;
  std::optional<unsigned long long> samples;
  int resolution = 24;
  bool print_json = false;
  int spectrum_runs = 0;
  std::string svg_path;
  std::string spectrum_json_path;
  core::AttributeRequest attributes;  // --attributes, "auto" by default
  core::SampleOptions options;
};

// Parses the arguments; returns an exit code on error or help.
std::optional<int> parse(const Args& args, SampleCommand& command) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    auto value = [&](std::string_view name) -> std::optional<std::string> {
      if (i + 1 >= args.size()) {
        print_error(std::string(name) + " needs a value");
        return std::nullopt;
      }
      return args[++i];
    };
    if (arg == "--attributes") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      auto request = core::parse_attribute_list(*text);
      if (!request) {
        std::string_view why = request.error().message;
        if (why.starts_with("attributes: "))
          why.remove_prefix(std::string_view("attributes: ").size());
        print_error("--attributes: " + std::string(why));
        return kExitUsage;
      }
      command.attributes = *request;
      continue;
    }
    if (arg == "-h" || arg == "--help") {
      std::fputs(kSampleHelp, stdout);
      return kExitOk;
    } else if (arg == "-n" || arg == "--samples") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      command.samples = parse_count(arg, *text);
      if (!command.samples) return kExitUsage;
    } else if (arg == "-o" || arg == "--output") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      command.output = *text;
    } else if (arg == "--seed") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      auto seed = parse_count(arg, *text);
      if (!seed) return kExitUsage;
      command.options.seed = *seed;
    } else if (arg == "--tolerance") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      auto tolerance = parse_number(arg, *text);
      if (!tolerance) return kExitUsage;
      command.options.count_tolerance = *tolerance;
    } else if (arg == "--max-vertices") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      auto budget = parse_count(arg, *text);
      if (!budget) return kExitUsage;
      command.options.domain.max_vertices = *budget;
    } else if (arg == "--threads") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      auto threads = parse_count(arg, *text);
      if (!threads || *threads > 1024) {
        if (threads) print_error("--threads must be in [0, 1024], got " + *text);
        return kExitUsage;
      }
      command.options.threads = static_cast<unsigned>(*threads);
    } else if (arg == "--edges-per-radius") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      auto edges = parse_number(arg, *text);
      if (!edges) return kExitUsage;
      command.options.domain.radius_in_edges = *edges;
    } else if (arg == "--relax") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      auto sweeps = parse_count(arg, *text);
      if (!sweeps || *sweeps > 20) {
        if (sweeps) print_error("--relax must be in [0, 20] sweeps, got " + *text);
        return kExitUsage;
      }
      command.options.relax_sweeps = static_cast<int>(*sweeps);
    } else if (arg == "--resolution") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      auto resolution = parse_count(arg, *text);
      if (!resolution || *resolution < 1 || *resolution > 512) {
        if (resolution) print_error("--resolution must be in [1, 512], got " + *text);
        return kExitUsage;
      }
      command.resolution = static_cast<int>(*resolution);
    } else if (arg == "--spectrum") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      auto runs = parse_count(arg, *text);
      if (!runs) return kExitUsage;
      if (*runs < 1 || *runs > 64) {
        print_error("--spectrum expects a number of runs in [1, 64], got " + *text);
        return kExitUsage;
      }
      command.spectrum_runs = static_cast<int>(*runs);
    } else if (arg == "--svg") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      command.svg_path = *text;
    } else if (arg == "--spectrum-json") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      command.spectrum_json_path = *text;
    } else if (arg == "--exact") {
      command.options.exact_count = true;
    } else if (arg == "--uniform") {
      command.options.use_adaptive_radius = false;
    } else if (arg == "--no-features") {
      command.options.use_features = false;
    } else if (arg == "--dither") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      auto amount = parse_number(arg, *text);
      if (!amount) return kExitUsage;
      if (!(*amount >= 0 && *amount < 0.5)) {
        print_error("--dither expects a fraction of the edge in [0, 0.5), got " + *text);
        return kExitUsage;
      }
      command.options.domain.dithered = *amount > 0;
      command.options.domain.dither_amount = *amount;
    } else if (arg == "--no-dither") {
      command.options.domain.dithered = false;
    } else if (arg == "--unfolded-edges") {
      command.options.domain.unfolded_edges = true;
    } else if (arg == "--plain-edges") {
      command.options.domain.unfolded_edges = false;
    } else if (arg == "--no-fill") {
      command.options.fill_gaps = false;
    } else if (arg == "--no-chord-test") {
      command.options.chord_test = false;
    } else if (arg == "--domain") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      if (*text == "refined") {
        command.options.domain.kind = core::DomainKind::kRefined;
      } else if (*text == "levels") {
        command.options.domain.kind = core::DomainKind::kSubdivisionLevels;
      } else {
        print_error("--domain expects 'refined' or 'levels', got '" + *text + "'");
        return kExitUsage;
      }
    } else if (arg == "--json") {
      command.print_json = true;
    } else if (!arg.empty() && arg[0] == '-') {
      print_error("unknown option '" + arg + "' (see 'bluedart sample --help')");
      return kExitUsage;
    } else if (command.input.empty()) {
      command.input = arg;
    } else {
      print_error("unexpected argument '" + arg + "': only one INPUT is taken");
      return kExitUsage;
    }
  }
  if (command.input.empty()) {
    print_error("missing INPUT (a mesh file or builtin:NAME)");
    return kExitUsage;
  }
  if (!command.samples) {
    print_error("missing -n N (the number of samples)");
    return kExitUsage;
  }
  if (command.output.empty()) {
    print_error("missing -o OUT (the output file)");
    return kExitUsage;
  }
  if (command.spectrum_runs == 0 &&
      (!command.svg_path.empty() || !command.spectrum_json_path.empty())) {
    print_error("--svg and --spectrum-json need --spectrum K");
    return kExitUsage;
  }
  if (command.print_json && command.spectrum_json_path == "-") {
    print_error("--json and --spectrum-json - would both write to stdout");
    return kExitUsage;
  }
  command.options.target_count = *command.samples;
  if (auto valid = core::validate(command.options); !valid) {
    print_error(valid.error().message);
    return kExitUsage;
  }
  return std::nullopt;
}

}  // namespace

core::Result<core::io::LoadedMesh> load_input(const std::string& input, int resolution,
                                              bool read_attributes) {
  constexpr std::string_view kBuiltin = "builtin:";
  if (input.starts_with(kBuiltin)) {
    auto shape = core::make_shape(std::string_view(input).substr(kBuiltin.size()), resolution);
    if (!shape) {
      return core::make_error(shape.error().code, input + ": " + shape.error().message);
    }
    core::io::LoadedMesh loaded;  // no attributes: a built-in shape's samples carry face only
    loaded.mesh = std::move(*shape);
    return loaded;
  }
  core::io::ReadOptions options;
  options.read_attributes = read_attributes;
  return core::io::read_mesh_file(input, options);  // its errors name the file
}

core::Result<core::TriangleMesh> load_input_mesh(const std::string& input, int resolution) {
  auto loaded = load_input(input, resolution, false);
  if (!loaded) return std::unexpected(loaded.error());
  return std::move(loaded->mesh);
}

int run_sample(const Args& args) {
  SampleCommand command;
  if (auto exit = parse(args, command)) return *exit;

  const core::io::Format output_format =
      core::io::format_from_extension(std::filesystem::path(command.output).extension().string());
  if (output_format != core::io::Format::kPly && output_format != core::io::Format::kGlb &&
      output_format != core::io::Format::kDraco && output_format != core::io::Format::kXyz) {
    print_error("cannot tell the output format of '" + command.output +
                "': use .ply, .glb, .drc or .xyz");
    return kExitUsage;
  }

  // Images are decoded only when an attribute may need them.
  const bool read_attributes = command.attributes.automatic ||
                               command.attributes.selection != core::AttributeSelection::none();
  auto loaded = load_input(command.input, command.resolution, read_attributes);
  if (!loaded) {
    print_error(loaded.error().message);
    return exit_code_for(loaded.error());
  }
  const core::TriangleMesh* mesh = &loaded->mesh;

  const bool show_progress = stderr_is_terminal();
  if (show_progress) {
    command.options.progress = [](const core::Progress& progress) {
      draw_progress(core::to_string(progress.stage), progress.fraction);
      return true;
    };
  }
  auto result = core::sample(*mesh, command.options);
  if (show_progress) end_progress();
  if (!result) {
    print_error(command.input + ": " + result.error().message);
    return exit_code_for(result.error());
  }
  auto transferred =
      core::transfer_attributes(*mesh, loaded->attributes, command.attributes, result->points);
  if (!transferred) {
    print_error(command.input + ": " + transferred.error().message);
    return exit_code_for(transferred.error());
  }
  for (const std::string& warning : transferred->warnings) print_error("warning: " + warning);

  core::io::Metadata metadata;
  metadata["generator"] = "\"bluedart " BLUEDART_VERSION "\"";
  metadata["requested_count"] = std::to_string(command.options.target_count);
  metadata["seed"] = std::to_string(command.options.seed);
  metadata["features"] = command.options.use_features ? "true" : "false";
  metadata["adaptive"] = command.options.use_adaptive_radius ? "true" : "false";
  metadata["min_radius"] = nlohmann::json(result->report.min_radius).dump();
  metadata.merge(server::attribute_metadata(*transferred, loaded->attributes));
  if (auto written =
          core::io::write_points_file(result->points, command.output, output_format, metadata);
      !written) {
    print_error(written.error().message);
    return kExitCannotWrite;
  }

  const core::SampleReport& report = result->report;
  if (command.print_json) {
    nlohmann::json json = report_to_json(report);
    json["input"] = command.input;
    json["output"] = command.output;
    json["attributes"] = attribute_report_to_json(*transferred);
    std::cout << proto::to_text(json) << std::endl;
  } else {
    std::fprintf(stderr,
                 "bluedart: %zu samples (%zu corner, %zu sharp, %zu smooth) of %zu requested "
                 "in %.0f ms, %d pass(es); wrote %s\n",
                 report.output_count, report.count_per_class[2], report.count_per_class[1],
                 report.count_per_class[0], report.requested_count, report.timings.total_ms,
                 report.passes, command.output.c_str());
  }
  if (command.spectrum_runs > 0) {
    SpectrumOutputs outputs;
    outputs.json_path = command.spectrum_json_path;
    outputs.svg_path = command.svg_path;
    outputs.title = command.input + ", " + std::to_string(report.output_count) + " samples, " +
                    std::to_string(command.spectrum_runs) + " run(s)";
    command.options.progress = {};
    return run_sample_spectrum(*mesh, command.options, command.spectrum_runs, &result->points,
                               outputs);
  }
  return kExitOk;
}

int run_shapes(const Args& args) {
  if (!args.empty() && (args[0] == "-h" || args[0] == "--help")) {
    std::puts("usage: bluedart shapes\nLists the built-in shapes usable as builtin:NAME.");
    return kExitOk;
  }
  for (const std::string& name : core::shape_names()) std::puts(name.c_str());
  return kExitOk;
}

}  // namespace bluedart::cli
