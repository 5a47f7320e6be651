#pragma once
// What `bluedart sample` and `bluedart remesh` share: the sampling flags (one parser for
// both, so a flag means the same in each and its errors name it the same way), the input
// read with its attributes, and the attribute transfer with the metadata both write.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/point_set.h"
#include "bluedart/core/sampler.h"
#include "cli.h"

namespace bluedart::cli {

/// The commands' SampleOptions before any flag: the library's, with the machine's memory as
/// the memory budget.
core::SampleOptions default_sampling_options();

/// The sampling part of a command line.
struct SamplingFlags {
  std::optional<unsigned long long> count;  ///< -n N (samples, or the remesh's vertices)
  int resolution = 24;                      ///< --resolution of builtin shapes, [1, 512]
  core::AttributeRequest attributes;        ///< --attributes, "auto" by default
  /// --max-image-pixels: images claiming more are not decoded (ReadOptions::max_image_pixels).
  std::size_t max_image_pixels = core::io::ReadOptions{}.max_image_pixels;
  /// target_count is set from `count` by the command; max_memory_bytes starts as this
  /// machine's memory (core::machine_memory_bytes), so that a job that cannot fit is refused
  /// before it starts instead of running out of memory.
  core::SampleOptions options = default_sampling_options();
};

/// `error`'s message, with the flag that sets the limit it names when it is a kLimitExceeded
/// of the memory budget (--max-memory) or of the vertex budget (--max-vertices).
std::string with_limit_flag(const core::Error& error);

/// The help lines of the shared flags, in the commands' --help layout.
extern const char* const kSamplingFlagsHelp;

enum class FlagParse {
  kNotSampling,  ///< args[i] is none of the shared flags: the command's own, or unknown
  kTaken,        ///< args[i] (and its value, `i` advanced past it) went into `flags`
  kBad,          ///< a bad or missing value; the error, naming the flag, was printed
};

/// A --max-memory value: decimal bytes with an optional binary k, M, G or T suffix ("512M",
/// "2G", "1073741824"); nullopt for anything else or a value past 2^64.
std::optional<std::size_t> parse_memory_size(std::string_view text);

/// Parses args[i] if it is a shared flag: -n / `count_name` ("--samples", "--vertices"),
/// --seed, --exact, --tolerance, --uniform, --no-features, --threads, --max-memory, --attributes,
/// --max-image-pixels, --resolution, --max-vertices, --edges-per-radius, --relax, --domain,
/// --dither, --no-dither, --plain-edges, --unfolded-edges, --no-fill, --no-chord-test.
FlagParse parse_sampling_flag(const Args& args, std::size_t& i, std::string_view count_name,
                              SamplingFlags& flags);

/// The last branch of both commands' argument loops: `arg` is the one positional INPUT, or
/// an unknown flag. False after printing why ("unknown option '--x' (see 'bluedart remesh
/// --help')", "unexpected argument 'b': only one INPUT is taken").
bool take_input_argument(const std::string& arg, std::string_view command, std::string& input);

/// Reads INPUT (a file or builtin:NAME) as the flags ask: attributes and images only when
/// --attributes may need them. Errors name the file.
core::Result<core::io::LoadedMesh> load_sampling_input(const std::string& input,
                                                       const SamplingFlags& flags);

/// The attribute stage on `points` (the samples, or a remesh's vertices, on `loaded`'s mesh)
/// as --attributes asks; its warnings printed on stderr. Errors as core::transfer_attributes.
core::Result<core::AttributeReport> transfer_sample_attributes(const core::io::LoadedMesh& loaded,
                                                               const SamplingFlags& flags,
                                                               core::PointSet& points);

/// The metadata both commands write beside their output: generator, requested_count, seed,
/// features, adaptive, min_radius, and the attribute stage's (server::attribute_metadata).
core::io::Metadata sampling_metadata(const SamplingFlags& flags, const core::SampleReport& report,
                                     const core::AttributeReport& attributes,
                                     const core::io::LoadedMesh& loaded);

}  // namespace bluedart::cli
