// `bluedart submit`, `bluedart status`, `bluedart cancel`, `bluedart jobs`: remote mode over
// the client library.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "commands.h"

namespace bluedart::cli {
namespace {

constexpr const char* kDefaultUrl = "http://127.0.0.1:8080";

constexpr const char* kSubmitHelp =
    "usage: bluedart submit INPUT -n N -o OUT.glb [options]\n"
    "\n"
    "Sends INPUT (a mesh file, or builtin:NAME) to a bluedart server, waits for the job and\n"
    "writes the points to OUT (.glb, .ply, .drc or .xyz by extension); with --mesh, the\n"
    "remeshed surface (.glb, .ply, .obj or .off; see 'bluedart remesh --help').\n"
    "\n"
    "options:\n"
    "  --server URL         server (default $BLUEDART_URL, else http://127.0.0.1:8080)\n"
    "  --token-file PATH    bearer token for the server (default $BLUEDART_TOKEN)\n"
    "  -n, --samples N      number of samples wanted (required)\n"
    "  -o, --output PATH    output file (required unless --no-wait)\n"
    "  --attributes LIST    auto (default), none, all, or a comma-separated list of face,\n"
    "                       uv, color, material (see 'bluedart sample --help')\n"
    "  --spectrum PATH      also compute the spectrum and write its JSON to PATH\n"
    "  --runs K             spectrum runs averaged (default 8)\n"
    "  --seed S             random seed (default 1); same seed, same output as local mode\n"
    "  --exact              exactly N samples\n"
    "  --uniform            one radius everywhere\n"
    "  --plain-edges        geodesics on M_sub's edges only (see 'bluedart sample --help')\n"
    "  --unfolded-edges     the default; kept for scripts\n"
    "  --no-fill            samples on M_sub's vertices only (see 'bluedart sample --help')\n"
    "  --relax K            K relaxation sweeps (see 'bluedart sample --help'; default 0)\n"
    "  --no-features        no feature classification\n"
    "  --mesh               output=mesh: a triangle mesh whose N vertices are the samples\n"
    "  --flips K            with --mesh: Delaunay flip sweeps (default 20; [0, 100])\n"
    "  --smooth K           with --mesh: smoothing iterations (default 0; [0, 50])\n"
    "  --resolution R       tessellation of builtin shapes (default 24)\n"
    "  --no-wait            print the job id and return at once\n"
    "  --idempotency-key K  sent as Idempotency-Key (1-255 visible ASCII characters): the\n"
    "                       same K again returns the first job instead of a second one, so\n"
    "                       a submit whose answer was lost is retried (twice, 1 s apart)\n"
    "  -h, --help           this text\n"
    "\n"
    "exit codes: 0 ok, 1 usage or bad option, 2 bad input or failed job, 3 service\n"
    "unavailable (unreachable, draining, queue full), 4 cannot write output\n";

constexpr const char* kStatusHelp =
    "usage: bluedart status ID [--wait DURATION] [--server URL] [--token-file PATH]\n"
    "Prints the job's status document (JSON) on stdout. With --wait (10s, 500ms, or seconds;\n"
    "at most 30s) the server answers at the job's next change of state or stage, or after\n"
    "DURATION (one long poll, no polling).\n"
    "exit codes: 0 ok, 1 bad option, 2 unknown or expired job, 3 service unavailable\n";

constexpr const char* kJobsHelp =
    "usage: bluedart jobs [--state STATE] [--limit N] [--cursor C] [--server URL]\n"
    "                     [--token-file PATH]\n"
    "Prints one page of your jobs (the token's), newest first, as the JSON listing\n"
    "{\"jobs\": [status, ...], \"next\": cursor or null} on stdout. STATE: queued, running,\n"
    "succeeded, failed or cancelled; N in [1, 100] (default 20); C: the 'next' of the\n"
    "previous page.\n"
    "exit codes: 0 ok, 1 bad option, 3 service unavailable\n";

constexpr const char* kCancelHelp =
    "usage: bluedart cancel ID [--server URL] [--token-file PATH]\n"
    "Cancels a queued or running job and prints its status (JSON) on stdout.\n"
    "exit codes: 0 ok, 2 unknown, expired or already finished job, 3 service unavailable\n";

std::string default_server() {
  const char* url = std::getenv("BLUEDART_URL");
  return (url != nullptr && *url != '\0') ? std::string(url) : std::string(kDefaultUrl);
}

// Exit code of a failed call: unreachable, draining, saturated or broken server -> 3; a bad
// option -> 1; anything about the input or the job -> 2.
int exit_code_for(const client::Failure& failure) {
  if (failure.kind != client::FailureKind::kApi) return kExitUnavailable;
  if (failure.http_status == 429 || failure.http_status >= 500) return kExitUnavailable;
  if (failure.http_status == 400) return kExitUsage;
  return kExitBadInput;
}

// Writes text exactly as given; false (with a message) when it cannot.
bool write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out) out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    print_error("cannot write '" + path + "'");
    return false;
  }
  return true;
}

struct CommonArgs {
  std::string server = default_server();
  std::string token_file;
  std::string id;
  std::chrono::milliseconds wait{0};  // status --wait
};

// The bearer token: from --token-file when given, else $BLUEDART_TOKEN, else none.
std::optional<std::string> resolve_token(const std::string& token_file) {
  if (!token_file.empty()) {
    auto token = client::read_token_file(token_file);
    if (!token) {
      print_error("--token-file: " + token.error());
      return std::nullopt;
    }
    return *token;
  }
  const char* token = std::getenv("BLUEDART_TOKEN");
  return std::string(token != nullptr ? token : "");
}

// Parses `ID [--server URL] [--token-file PATH]` (and `--wait D` when `takes_wait`); returns
// an exit code on error or help.
std::optional<int> parse_id_command(const Args& args, const char* help, CommonArgs& out,
                                    bool takes_wait = false) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(help, stdout);
      return kExitOk;
    }
    if (arg == "--server") {
      if (i + 1 >= args.size()) {
        print_error("--server needs a value");
        return kExitUsage;
      }
      out.server = args[++i];
    } else if (arg == "--token-file") {
      if (i + 1 >= args.size()) {
        print_error("--token-file needs a value");
        return kExitUsage;
      }
      out.token_file = args[++i];
    } else if (takes_wait && arg == "--wait") {
      const auto wait = i + 1 < args.size() ? proto::parse_wait(args[i + 1]) : std::nullopt;
      if (!wait) {
        print_error("--wait needs a duration of at most 30s (10s, 500ms or seconds)" +
                    (i + 1 < args.size() ? ", got '" + args[i + 1] + "'" : std::string()));
        return kExitUsage;
      }
      out.wait = *wait;
      ++i;
    } else if (!arg.empty() && arg[0] == '-') {
      print_error("unknown option '" + arg + "'");
      return kExitUsage;
    } else if (out.id.empty()) {
      out.id = arg;
    } else {
      print_error("unexpected argument '" + arg + "'");
      return kExitUsage;
    }
  }
  if (out.id.empty()) {
    print_error("missing job ID");
    return kExitUsage;
  }
  if (auto valid = client::Client::check_url(out.server); !valid) {
    print_error(valid.error());
    return kExitUsage;
  }
  return std::nullopt;
}

client::Client make_client(const std::string& server, const std::string& token) {
  client::ClientOptions options;
  options.server_url = server;
  options.bearer_token = token;
  return client::Client(options);
}

void print_status(const proto::JobStatus& status) {
  std::puts(proto::to_text(proto::to_json(status)).c_str());
}

}  // namespace

int run_submit(const Args& args) {
  std::string server = default_server();
  std::string token_file;
  std::string input;
  std::string output;
  std::string spectrum_path;
  std::string idempotency_key;
  bool has_samples = false;
  bool no_wait = false;
  int resolution = 24;
  proto::SampleOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    auto value = [&]() -> std::optional<std::string> {
      if (i + 1 >= args.size()) {
        print_error(arg + " needs a value");
        return std::nullopt;
      }
      return args[++i];
    };
    if (arg == "--attributes") {
      auto text = value();
      if (!text) return kExitUsage;
      auto canonical = proto::canonical_attribute_list(*text);
      if (!canonical) {
        print_error("--attributes: " + canonical.error().message);
        return kExitUsage;
      }
      options.attributes = std::move(*canonical);
      continue;
    }
    if (arg == "-h" || arg == "--help") {
      std::fputs(kSubmitHelp, stdout);
      return kExitOk;
    } else if (arg == "--server") {
      auto text = value();
      if (!text) return kExitUsage;
      server = *text;
    } else if (arg == "--token-file") {
      auto text = value();
      if (!text) return kExitUsage;
      token_file = *text;
    } else if (arg == "-n" || arg == "--samples") {
      auto text = value();
      if (!text) return kExitUsage;
      auto count = parse_count(arg, *text);
      if (!count) return kExitUsage;
      options.samples = *count;
      has_samples = true;
    } else if (arg == "-o" || arg == "--output") {
      auto text = value();
      if (!text) return kExitUsage;
      output = *text;
    } else if (arg == "--spectrum") {
      auto text = value();
      if (!text) return kExitUsage;
      spectrum_path = *text;
      options.spectrum = true;
    } else if (arg == "--runs") {
      auto text = value();
      if (!text) return kExitUsage;
      auto runs = parse_count(arg, *text);
      if (!runs) return kExitUsage;
      options.runs = static_cast<int>(std::min<unsigned long long>(*runs, 1u << 30));
    } else if (arg == "--seed") {
      auto text = value();
      if (!text) return kExitUsage;
      auto seed = parse_count(arg, *text);
      if (!seed) return kExitUsage;
      options.seed = *seed;
    } else if (arg == "--resolution") {
      auto text = value();
      if (!text) return kExitUsage;
      auto parsed = parse_count(arg, *text);
      if (!parsed || *parsed < 1 || *parsed > 512) {
        if (parsed) print_error("--resolution must be in [1, 512], got " + *text);
        return kExitUsage;
      }
      resolution = static_cast<int>(*parsed);
    } else if (arg == "--relax") {
      auto text = value();
      if (!text) return kExitUsage;
      auto parsed = parse_count(arg, *text);
      if (!parsed || *parsed > 20) {
        if (parsed) print_error("--relax must be in [0, 20] sweeps, got " + *text);
        return kExitUsage;
      }
      options.relax = static_cast<int>(*parsed);
    } else if (arg == "--flips" || arg == "--smooth") {
      auto text = value();
      if (!text) return kExitUsage;
      auto parsed = parse_count(arg, *text);
      const std::uint64_t most =
          arg == "--flips" ? proto::kMaxFlipSweeps : proto::kMaxSmoothingIterations;
      if (!parsed || *parsed > most) {
        if (parsed) {
          print_error(arg + " must be in [0, " + std::to_string(most) + "], got " + *text);
        }
        return kExitUsage;
      }
      (arg == "--flips" ? options.flip_sweeps : options.smoothing_iterations) =
          static_cast<int>(*parsed);
    } else if (arg == "--mesh") {
      options.output = proto::OutputKind::kMesh;
    } else if (arg == "--exact") {
      options.exact = true;
    } else if (arg == "--uniform") {
      options.adaptive = false;
    } else if (arg == "--unfolded-edges") {
      options.unfolded = true;
    } else if (arg == "--plain-edges") {
      options.unfolded = false;
    } else if (arg == "--no-fill") {
      options.fill = false;
    } else if (arg == "--no-features") {
      options.features = false;
    } else if (arg == "--no-wait") {
      no_wait = true;
    } else if (arg == "--idempotency-key") {
      auto text = value();
      if (!text) return kExitUsage;
      const bool visible =
          std::all_of(text->begin(), text->end(), [](char c) { return c >= 0x21 && c <= 0x7e; });
      if (text->empty() || text->size() > 255 || !visible) {
        print_error("--idempotency-key must be 1 to 255 visible ASCII characters");
        return kExitUsage;
      }
      idempotency_key = *text;
    } else if (!arg.empty() && arg[0] == '-') {
      print_error("unknown option '" + arg + "' (see 'bluedart submit --help')");
      return kExitUsage;
    } else if (input.empty()) {
      input = arg;
    } else {
      print_error("unexpected argument '" + arg + "': only one INPUT is taken");
      return kExitUsage;
    }
  }
  if (input.empty()) {
    print_error("missing INPUT (a mesh file or builtin:NAME)");
    return kExitUsage;
  }
  if (!has_samples) {
    print_error("missing -n N (the number of samples)");
    return kExitUsage;
  }
  if (output.empty() && !no_wait) {
    print_error("missing -o OUT (the output file), or --no-wait");
    return kExitUsage;
  }
  if (!output.empty()) {
    const std::string extension = std::filesystem::path(output).extension().string();
    const auto format =
        proto::output_format_from_string(extension.empty() ? "" : extension.substr(1));
    if (!format || !proto::can_encode(options.output, *format)) {
      print_error("cannot tell the output format of '" + output + "': use " +
                  (options.output == proto::OutputKind::kMesh ? ".glb, .ply, .obj or .off"
                                                              : ".glb, .ply, .drc or .xyz") +
                  " for " + std::string(proto::to_string(options.output)));
      return kExitUsage;
    }
    options.format = *format;
    // Fail before the job runs when the result could not be written anyway.
    const auto folder = std::filesystem::path(output).parent_path();
    std::error_code error;
    if (!folder.empty() && !std::filesystem::is_directory(folder, error)) {
      print_error("cannot write '" + output + "': no folder '" + folder.string() + "'");
      return kExitCannotWrite;
    }
  }
  if (auto valid = proto::validate(options); !valid) {
    print_error(valid.error().message);
    return kExitUsage;
  }
  if (auto valid = client::Client::check_url(server); !valid) {
    print_error(valid.error());
    return kExitUsage;
  }

  std::string bytes;
  constexpr std::string_view kBuiltin = "builtin:";
  if (input.starts_with(kBuiltin)) {
    auto mesh = core::make_shape(std::string_view(input).substr(kBuiltin.size()), resolution);
    if (!mesh) {
      print_error(mesh.error().message);
      return kExitUsage;
    }
    bytes = core::io::write_mesh_obj(*mesh);
  } else {
    auto read = core::io::read_file_bytes(input, std::size_t{1} << 32);
    if (!read) {
      print_error(read.error().message);
      return kExitBadInput;
    }
    bytes = std::move(*read);
  }

  const auto token = resolve_token(token_file);
  if (!token) return kExitUsage;
  client::Client client = make_client(server, *token);
  auto submitted = client.submit(bytes, options, idempotency_key);
  // With a key a lost answer is safe to ask again: the server returns the first job.
  for (int retry = 0; retry < 2 && !idempotency_key.empty() && !submitted &&
                      submitted.error().kind == client::FailureKind::kTransport;
       ++retry) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    submitted = client.submit(bytes, options, idempotency_key);
  }
  if (!submitted) {
    print_error(input + ": " + submitted.error().describe());
    return exit_code_for(submitted.error());
  }
  const std::string id = submitted->id;
  if (no_wait) {
    std::puts(id.c_str());
    return kExitOk;
  }
  const bool show_progress = stderr_is_terminal();
  auto finished = client.wait(id, [&](const proto::JobStatus& status) {
    if (show_progress) draw_progress(status.stage, status.progress);
    return true;
  });
  if (show_progress) end_progress();
  if (!finished) {
    print_error("job " + id + ": " + finished.error().describe());
    return exit_code_for(finished.error());
  }
  if (finished->state != proto::JobState::kSucceeded) {
    const std::string why = finished->error
                                ? finished->error->code + ": " + finished->error->message
                                : std::string("no reason given");
    print_error("job " + id + " " + std::string(proto::to_string(finished->state)) + ": " + why);
    if (finished->error && finished->error->code == proto::error_code::kInvalidArgument) {
      return kExitUsage;
    }
    return kExitBadInput;
  }
  auto points =
      options.output == proto::OutputKind::kMesh ? client.fetch_mesh(id) : client.fetch_points(id);
  if (!points) {
    print_error("job " + id + ": " + points.error().describe());
    return exit_code_for(points.error());
  }
  if (!write_file(output, *points)) return kExitCannotWrite;
  if (options.spectrum) {
    auto spectrum = client.fetch_spectrum_json(id);
    if (!spectrum) {
      print_error("job " + id + ": " + spectrum.error().describe());
      return exit_code_for(spectrum.error());
    }
    if (!write_file(spectrum_path, *spectrum)) return kExitCannotWrite;
  }
  const proto::ResultSummary& summary = *finished->result;
  for (const std::string& warning : summary.warnings) print_error("warning: " + warning);
  std::fprintf(stderr,
               "bluedart: job %s: %llu samples (%llu corner, %llu sharp, %llu smooth) of %llu "
               "requested in %.0f ms; wrote %s\n",
               id.c_str(), static_cast<unsigned long long>(summary.count),
               static_cast<unsigned long long>(summary.per_class[2]),
               static_cast<unsigned long long>(summary.per_class[1]),
               static_cast<unsigned long long>(summary.per_class[0]),
               static_cast<unsigned long long>(summary.requested), finished->timings.running_ms,
               output.c_str());
  return kExitOk;
}

int run_status(const Args& args) {
  CommonArgs parsed;
  if (auto exit = parse_id_command(args, kStatusHelp, parsed, true)) return *exit;
  const auto token = resolve_token(parsed.token_file);
  if (!token) return kExitUsage;
  client::Client client = make_client(parsed.server, *token);
  auto status = client.status(parsed.id, parsed.wait);
  if (!status) {
    print_error(status.error().describe());
    return exit_code_for(status.error());
  }
  print_status(*status);
  return kExitOk;
}

int run_cancel(const Args& args) {
  CommonArgs parsed;
  if (auto exit = parse_id_command(args, kCancelHelp, parsed)) return *exit;
  const auto token = resolve_token(parsed.token_file);
  if (!token) return kExitUsage;
  client::Client client = make_client(parsed.server, *token);
  auto status = client.cancel(parsed.id);
  if (!status) {
    print_error(status.error().describe());
    return exit_code_for(status.error());
  }
  print_status(*status);
  return kExitOk;
}

int run_jobs(const Args& args) {
  std::string server = default_server();
  std::string token_file;
  client::ListOptions list;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(kJobsHelp, stdout);
      return kExitOk;
    }
    const bool takes_value = arg == "--server" || arg == "--token-file" || arg == "--state" ||
                             arg == "--limit" || arg == "--cursor";
    if (!takes_value) {
      print_error("unknown " + std::string(!arg.empty() && arg[0] == '-' ? "option" : "argument") +
                  " '" + arg + "' (see 'bluedart jobs --help')");
      return kExitUsage;
    }
    if (i + 1 >= args.size()) {
      print_error(arg + " needs a value");
      return kExitUsage;
    }
    const std::string& text = args[++i];
    if (arg == "--server") {
      server = text;
    } else if (arg == "--token-file") {
      token_file = text;
    } else if (arg == "--state") {
      list.state = proto::job_state_from_string(text);
      if (!list.state) {
        print_error("--state must be queued, running, succeeded, failed or cancelled, got '" +
                    text + "'");
        return kExitUsage;
      }
    } else if (arg == "--limit") {
      auto limit = parse_count(arg, text);
      if (!limit) return kExitUsage;
      if (*limit < 1 || *limit > 100) {
        print_error("--limit must be in [1, 100], got " + text);
        return kExitUsage;
      }
      list.limit = static_cast<std::size_t>(*limit);
    } else {
      list.cursor = text;
    }
  }
  if (auto valid = client::Client::check_url(server); !valid) {
    print_error(valid.error());
    return kExitUsage;
  }
  const auto token = resolve_token(token_file);
  if (!token) return kExitUsage;
  client::Client client = make_client(server, *token);
  auto page = client.list_jobs(list);
  if (!page) {
    print_error(page.error().describe());
    return exit_code_for(page.error());
  }
  std::puts(proto::to_text(proto::to_json(*page)).c_str());
  return kExitOk;
}

}  // namespace bluedart::cli
