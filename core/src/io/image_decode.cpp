#include "io/image_decode.h"

#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <utility>

#include "io/isolated.h"

// The declarations only; stb_image_impl.cpp holds the implementation (same configuration).
#define STBI_NO_STDIO
#include <stb_image.h>

namespace bluedart::core::io::detail {

// Defined in stb_image_impl.cpp, where stb's static state and functions are visible.
void clear_stb_failure_reason();
int stb_png_info(const unsigned char* bytes, int length, int* width, int* height, int* channels);
int stb_jpeg_info(const unsigned char* bytes, int length, int* width, int* height, int* channels);

namespace {

// Phases: (1) sniff the container from its magic bytes, (2) read the claimed size from the
// header with our own reader (PNG IHDR, JPEG SOF: no third-party code runs in this process
// when the image is isolated) and refuse it against the limits, (3) in the child (or here),
// stb reads the header again, the same checks run on its answer, then the pixels are decoded,
// (4) the parent accepts only pixels of the size the header claimed.

constexpr std::uint32_t kMaxSide = 65535;  // larger sides are refused before decoding

enum class Container { kPng, kJpeg };

struct Header {
  Container container = Container::kPng;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
};

bool starts_with(std::string_view bytes, std::string_view magic, std::size_t at = 0) {
  return bytes.size() >= at + magic.size() && bytes.substr(at, magic.size()) == magic;
}

// What non-PNG, non-JPEG bytes look like, for the kUnsupported message.
std::string_view looks_like(std::string_view bytes) {
  using namespace std::string_view_literals;
  if (starts_with(bytes, "GIF87a"sv) || starts_with(bytes, "GIF89a"sv)) return "a GIF image";
  if (starts_with(bytes, "BM"sv)) return "a BMP image";
  if (starts_with(bytes, "RIFF"sv) && starts_with(bytes, "WEBP"sv, 8)) return "a WebP image";
  if (starts_with(bytes, "\xABKTX 20\xBB\r\n\x1A\n"sv)) return "a KTX2 texture";
  if (starts_with(bytes, "\xABKTX 11\xBB\r\n\x1A\n"sv)) return "a KTX texture";
  if (starts_with(bytes, "DDS "sv)) return "a DDS texture";
  if (starts_with(bytes, "II*\0"sv) || starts_with(bytes, "MM\0*"sv)) return "a TIFF image";
  if (starts_with(bytes, "ftyp"sv, 4) &&
      (starts_with(bytes, "avif"sv, 8) || starts_with(bytes, "avis"sv, 8))) {
    return "an AVIF image";
  }
  if (starts_with(bytes, "ftyp"sv, 4) &&
      (starts_with(bytes, "heic"sv, 8) || starts_with(bytes, "mif1"sv, 8))) {
    return "a HEIF image";
  }
  if (starts_with(bytes, "qoif"sv)) return "a QOI image";
  if (starts_with(bytes, "\xFF\x0A"sv)) return "a JPEG XL image";
  if (starts_with(bytes, "\0\0\0\x0CJXL \r\n\x87\n"sv)) return "a JPEG XL image";
  if (starts_with(bytes, "\0\0\0\x0CjP  \r\n\x87\n"sv)) return "a JPEG 2000 image";
  if (starts_with(bytes, "<svg"sv) || starts_with(bytes, "<?xml"sv)) return "an SVG/XML document";
  return "of an unknown format";
}

std::uint32_t big_endian(std::string_view bytes, std::size_t at, int count) {
  std::uint32_t value = 0;
  for (int i = 0; i < count; ++i) value = (value << 8) | static_cast<std::uint8_t>(bytes[at + i]);
  return value;
}

Result<Header> read_png_header(std::string_view bytes, std::string_view name) {
  // Signature (8), then the first chunk must be IHDR: length 13 (4), type (4), width, height.
  constexpr std::size_t kIhdrEnd = 8 + 4 + 4 + 13;
  if (bytes.size() < kIhdrEnd) {
    return make_error(ErrorCode::kBadInput,
                      std::string(name) + " is a truncated PNG: " + std::to_string(bytes.size()) +
                          " bytes end before its header (IHDR)");
  }
  const std::string_view type = bytes.substr(12, 4);
  if (type == "CgBI") {
    return make_error(ErrorCode::kUnsupported,
                      std::string(name) +
                          " is an Apple CgBI PNG (not a standard PNG); only PNG and "
                          "JPEG images are decoded");
  }
  if (type != "IHDR" || big_endian(bytes, 8, 4) != 13) {
    return make_error(
        ErrorCode::kBadInput,
        std::string(name) + " is a corrupt PNG: its first chunk is not a 13-byte IHDR");
  }
  return Header{Container::kPng, big_endian(bytes, 16, 4), big_endian(bytes, 20, 4)};
}

// Walks the JPEG's marker segments up to the frame header (SOFn), as a decoder does, and names
// the coding processes stb_image does not implement.
Result<Header> read_jpeg_header(std::string_view bytes, std::string_view name) {
  const auto truncated = [&] {
    return make_error(ErrorCode::kBadInput, std::string(name) +
                                                " is a truncated or corrupt JPEG: no frame "
                                                "header (SOF) before the end of its " +
                                                std::to_string(bytes.size()) + " bytes");
  };
  std::size_t at = 2;  // after SOI
  for (;;) {
    // Bytes between segments that are not a marker are skipped; so are 0xFF fill bytes.
    while (at < bytes.size() && static_cast<std::uint8_t>(bytes[at]) != 0xFF) ++at;
    while (at < bytes.size() && static_cast<std::uint8_t>(bytes[at]) == 0xFF) ++at;
    if (at >= bytes.size()) return truncated();
    const auto marker = static_cast<std::uint8_t>(bytes[at++]);
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) continue;  // no length field
    if (marker == 0xD9 || marker == 0xDA) {
      return make_error(ErrorCode::kBadInput,
                        std::string(name) + " is a corrupt JPEG: " +
                            (marker == 0xD9 ? "it ends (EOI)" : "a scan (SOS) starts") +
                            " before the frame header (SOF)");
    }
    if (at + 2 > bytes.size()) return truncated();
    const std::uint32_t length = big_endian(bytes, at, 2);
    if (length < 2 || at + length > bytes.size()) return truncated();
    const bool is_frame =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (!is_frame) {
      at += length;
      continue;
    }
    if (marker != 0xC0 && marker != 0xC1 && marker != 0xC2) {
      const char* process = marker == 0xC3 || marker == 0xCB     ? "lossless"
                            : (marker >= 0xC5 && marker <= 0xC7) ? "hierarchical"
                            : marker >= 0xCD                     ? "hierarchical arithmetic-coded"
                                                                 : "arithmetic-coded";
      return make_error(ErrorCode::kUnsupported,
                        std::string(name) + " is a " + process +
                            " JPEG; only baseline and progressive (Huffman-coded) JPEGs are "
                            "decoded");
    }
    if (length < 8) return truncated();
    const auto precision = static_cast<std::uint8_t>(bytes[at + 2]);
    if (precision != 8) {
      return make_error(ErrorCode::kUnsupported, std::string(name) + " is a " +
                                                     std::to_string(precision) +
                                                     "-bit JPEG; only 8-bit JPEGs are decoded");
    }
    Header header{Container::kJpeg, big_endian(bytes, at + 5, 2), big_endian(bytes, at + 3, 2)};
    if (header.height == 0) {
      return make_error(ErrorCode::kUnsupported,
                        std::string(name) +
                            " is a JPEG whose height follows its first scan (DNL "
                            "marker), which is not decoded");
    }
    return header;
  }
}

// stb_image 2.27 (Debian's) trusts the 16 code counts of a Huffman table: a table with more
// than 256 codes overruns its fixed arrays inside the decoder's heap state (UBSan: index 257 out
// of bounds in stbi__build_huffman; later stb_image versions check it). So every DHT segment of
// the file (progressive JPEGs have them between scans too) is checked here before stb sees the
// bytes, at the positions stb reads: marker segments are walked by their lengths, and
// entropy-coded data is skipped to its next marker (0xFF not followed by 0x00 or a restart).
Result<void> check_jpeg_huffman_tables(std::string_view bytes, std::string_view name) {
  const auto byte = [&](std::size_t at) { return static_cast<std::uint8_t>(bytes[at]); };
  std::size_t at = 2;  // after SOI
  while (at < bytes.size()) {
    while (at < bytes.size() && byte(at) != 0xFF) ++at;
    while (at < bytes.size() && byte(at) == 0xFF) ++at;
    if (at >= bytes.size()) break;
    const std::uint8_t marker = byte(at++);
    if (marker == 0x00 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) continue;
    if (marker == 0xD9 || at + 2 > bytes.size()) break;  // EOI: stb reads no further
    const std::uint32_t length = big_endian(bytes, at, 2);
    if (length < 2) break;  // stb stops at such a segment too
    if (marker == 0xC4) {
      // Tables follow one another while the segment's length lasts, as stb reads them; stb
      // reads bytes past the end of the input as zeros, so a table cut by the end counts too.
      std::size_t table = at + 2;
      for (long left = static_cast<long>(length) - 2; left > 0 && table < bytes.size();) {
        std::uint32_t codes = 0;
        for (std::size_t bits = 1; bits <= 16 && table + bits < bytes.size(); ++bits) {
          codes += byte(table + bits);
        }
        if (codes > 256) {
          return make_error(ErrorCode::kBadInput,
                            std::string(name) +
                                " is a corrupt JPEG: a Huffman table (DHT at byte " +
                                std::to_string(at - 2) + ") has " + std::to_string(codes) +
                                " codes, more than 256");
        }
        left -= 17 + static_cast<long>(codes);
        table += 17 + codes;
      }
    }
    at += length;
  }
  return {};
}

Result<Header> read_header(std::string_view bytes, std::string_view name) {
  using namespace std::string_view_literals;
  if (bytes.empty()) {
    return make_error(ErrorCode::kBadInput, std::string(name) + " is empty (0 bytes)");
  }
  constexpr std::string_view kPng = "\x89PNG\r\n\x1A\n"sv, kJpeg = "\xFF\xD8\xFF"sv;
  if (starts_with(bytes, kPng)) return read_png_header(bytes, name);
  if (starts_with(bytes, kJpeg)) {
    auto header = read_jpeg_header(bytes, name);
    if (!header) return header;
    if (auto tables = check_jpeg_huffman_tables(bytes, name); !tables) {
      return std::unexpected(tables.error());
    }
    return header;
  }
  for (const auto& [magic, container] : {std::pair{kPng, "PNG"}, std::pair{kJpeg, "JPEG"}}) {
    if (bytes.size() >= 2 && bytes.size() < magic.size() && magic.starts_with(bytes)) {
      return make_error(ErrorCode::kBadInput, std::string(name) + " is a truncated " + container +
                                                  ": " + std::to_string(bytes.size()) +
                                                  " bytes, part of its signature");
    }
  }
  return make_error(ErrorCode::kUnsupported, std::string(name) + " is " +
                                                 std::string(looks_like(bytes)) +
                                                 "; only PNG and JPEG images are decoded");
}

// The size checks, run on the header here and again on stb's reading of it in the child.
Result<void> check_size(std::uint64_t width, std::uint64_t height, std::size_t byte_count,
                        std::string_view name, const ReadOptions& options) {
  const std::string claims = std::string(name) + " claims " + std::to_string(width) + " x " +
                             std::to_string(height) + " pixels";
  if (width == 0 || height == 0) {
    return make_error(ErrorCode::kBadInput, claims + " (an empty image)");
  }
  if (width > kMaxSide || height > kMaxSide) {
    return make_error(ErrorCode::kLimitExceeded, claims + ", over the largest side decoded (" +
                                                     std::to_string(kMaxSide) + " pixels)");
  }
  if (width * height > options.max_image_pixels) {
    return make_error(ErrorCode::kLimitExceeded, claims + ", over the limit of " +
                                                     std::to_string(options.max_image_pixels) +
                                                     " (max_image_pixels)");
  }
  if (byte_count > static_cast<std::size_t>(INT_MAX)) {  // stb_image takes an int length
    return make_error(ErrorCode::kLimitExceeded, std::string(name) + " has " +
                                                     std::to_string(byte_count) +
                                                     " bytes; images over 2 GiB are not decoded");
  }
  return {};
}

struct StbFree {
  void operator()(stbi_uc* pixels) const { stbi_image_free(pixels); }
};
using StbPixels = std::unique_ptr<stbi_uc, StbFree>;

// stb's reason for the failure just reported on this thread (thread-local in stb, see
// stb_image_impl.cpp; cleared before each call), as our error. Out of memory (the child's
// limit, or a real shortage) is "outofmem", or no reason with errno ENOMEM (stb sets none when
// an allocation returns null; malloc sets errno). stbi_load_from_memory probes PNG before
// JPEG, so a JPEG that fails without a reason is left with the probe's "bad png sig".
// "too large" is stb's own size cap (2^30 bytes of decoded samples).
Error stb_error(std::string_view name, Container container, std::string_view doing,
                int error_number) {
  const std::string format = container == Container::kPng ? "PNG" : "JPEG";
  std::string_view reason = stbi_failure_reason() != nullptr ? stbi_failure_reason() : "";
  if (container == Container::kJpeg && reason == "bad png sig") reason = "";
  if (reason == "outofmem" || (reason.empty() && error_number == ENOMEM)) {
    return Error{ErrorCode::kLimitExceeded,
                 std::string(name) + ": the " + format + " decoder ran out of memory while " +
                     std::string(doing) + " (limit: decoder_memory_bytes)"};
  }
  if (reason == "too large") {
    return Error{ErrorCode::kLimitExceeded,
                 std::string(name) + ": the " + format +
                     " decoder refuses its size (\"too large\": over 2^30 decoded bytes)"};
  }
  return Error{ErrorCode::kBadInput,
               std::string(name) + " is a truncated or corrupt " + format + ": " +
                   std::string(doing) + " failed (" +
                   (reason.empty() ? std::string("no reason given") : std::string(reason)) + ")"};
}

struct Decoded {
  StbPixels pixels;
  int width = 0;
  int height = 0;
};

// Phase 3: stb reads the header (checked again, and against what `header` says), then decodes
// to 8-bit RGBA (req_comp 4: grey, grey + alpha, palette and RGB expanded, 16-bit reduced).
// Reentrant: stb keeps no state between calls here (the flip flags are never set) and its
// failure reason is read at once on the calling thread.
Result<Decoded> decode_pixels(std::string_view bytes, std::string_view name, const Header& header,
                              const ReadOptions& options) {
  const std::string_view container = header.container == Container::kPng ? "PNG" : "JPEG";
  const auto info = header.container == Container::kPng ? stb_png_info : stb_jpeg_info;
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  const int length = static_cast<int>(bytes.size());  // check_size bounded it
  int width = 0, height = 0, channels = 0;
  clear_stb_failure_reason();
  errno = 0;
  if (info(data, length, &width, &height, &channels) == 0) {
    return std::unexpected(stb_error(name, header.container, "reading the header", errno));
  }
  if (auto size = check_size(static_cast<std::uint64_t>(width), static_cast<std::uint64_t>(height),
                             bytes.size(), name, options);
      !size) {
    return std::unexpected(size.error());
  }
  if (static_cast<std::uint32_t>(width) != header.width ||
      static_cast<std::uint32_t>(height) != header.height) {
    return make_error(ErrorCode::kBadInput,
                      std::string(name) + " is a corrupt " + std::string(container) +
                          ": its header " + "reads as " + std::to_string(header.width) + " x " +
                          std::to_string(header.height) + " and as " + std::to_string(width) +
                          " x " + std::to_string(height) + " pixels");
  }
  Decoded decoded;
  clear_stb_failure_reason();
  errno = 0;
  decoded.pixels.reset(
      stbi_load_from_memory(data, length, &decoded.width, &decoded.height, &channels, 4));
  if (!decoded.pixels) {
    return std::unexpected(stb_error(name, header.container, "decoding", errno));
  }
  if (decoded.width != width || decoded.height != height) {
    return make_error(ErrorCode::kInternal,
                      std::string(name) + ": the decoder returned " +
                          std::to_string(decoded.width) + " x " + std::to_string(decoded.height) +
                          " pixels after a header of " + std::to_string(width) + " x " +
                          std::to_string(height));
  }
  return decoded;
}

std::size_t rgba_bytes(std::uint64_t width, std::uint64_t height) {
  return static_cast<std::size_t>(width * height * 4);
}

// Defaults of the child's limits, sized from the header's claim and the input size (the
// figures behind them are in docs/input_meshes.md, section "Images").
IsolationLimits isolation_limits(const Header& header, std::size_t byte_count,
                                 const ReadOptions& options) {
  const double pixels = static_cast<double>(header.width) * header.height;
  const double megabytes = static_cast<double>(byte_count) / double(1 << 20);
  IsolationLimits limits;
  limits.cpu_seconds = options.decoder_cpu_seconds > 0
                           ? options.decoder_cpu_seconds
                           : 2.0 + 0.15 * pixels / 1e6 + 0.05 * megabytes;
  limits.memory_bytes = options.decoder_memory_bytes > 0
                            ? options.decoder_memory_bytes
                            : (std::size_t{256} << 20) +
                                  std::size_t{24} * header.width * header.height + 2 * byte_count;
  return limits;
}

}  // namespace

Result<Image> decode_image(std::string_view bytes, std::string_view name,
                           const ReadOptions& options) {
  auto header = read_header(bytes, name);
  if (!header) return std::unexpected(header.error());
  if (auto size = check_size(header->width, header->height, bytes.size(), name, options); !size) {
    return std::unexpected(size.error());
  }
  Image image;
  image.name = std::string(name);
  if (!options.isolate_decoder) {
    auto decoded = decode_pixels(bytes, name, *header, options);
    if (!decoded) return std::unexpected(decoded.error());
    image.width = decoded->width;
    image.height = decoded->height;
    const stbi_uc* pixels = decoded->pixels.get();
    image.rgba.assign(pixels, pixels + rgba_bytes(image.width, image.height));
    return image;
  }

  // Phase 4: the child sends width, height and the pixels; only the claimed size is accepted,
  // so the count read and the allocation here are bounded by the checks above.
  auto done = run_isolated(
      isolation_limits(*header, bytes.size(), options),
      [&](ChildWriter& out) -> Result<void> {
        auto decoded = decode_pixels(bytes, name, *header, options);
        if (!decoded) return std::unexpected(decoded.error());
        const auto width = static_cast<std::uint32_t>(decoded->width);
        const auto height = static_cast<std::uint32_t>(decoded->height);
        // A failed write leaves the result short, which the parent reports.
        (void)(out.put(width) && out.put(height) &&
               out.write(decoded->pixels.get(), rgba_bytes(width, height)));
        return {};
      },
      [&](ParentReader& in) {
        std::uint32_t width = 0, height = 0;
        if (!in.get(width) || !in.get(height)) return false;
        if (width != header->width || height != header->height) return false;
        image.width = static_cast<int>(width);
        image.height = static_cast<int>(height);
        image.rgba.resize(rgba_bytes(width, height));
        return in.read(image.rgba.data(), image.rgba.size());
      },
      name);
  if (!done) return std::unexpected(done.error());
  return image;
}

}  // namespace bluedart::core::io::detail
