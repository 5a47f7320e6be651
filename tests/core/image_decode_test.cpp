// The texture decoder (io/image_decode.h): PNG layouts round-trip to the RGBA that was encoded,
// JPEGs decode close to what was encoded, and hostile images (a decompression bomb, truncated
// and corrupt files, other formats, sizes over the limits) give their error code, never a crash.
// Every case runs in the decoder child and in this process, which must agree.
//
// PNGs come from tests/support/png_writer.h; JPEGs from stb_image_write's baseline encoder
// (Debian libstb-dev, the same package as the decoder, compiled into this test only).

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "io/image_decode.h"
#include "png_writer.h"
#include "test_data.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#include <stb_image_write.h>

namespace bluedart::core::io {
namespace {

using detail::decode_image;
using testing::encode_png;
using testing::encode_png_samples;
using testing::PngLayout;

constexpr const char* kName = "image 2 'x.png'";

ReadOptions options_for(bool isolated) {
  ReadOptions options;
  options.isolate_decoder = isolated;
  return options;
}

std::vector<std::uint8_t> random_bytes(std::size_t count, std::uint32_t seed) {
  std::mt19937 random(seed);
  std::vector<std::uint8_t> bytes(count);
  for (auto& byte : bytes) byte = static_cast<std::uint8_t>(random());
  return bytes;
}

std::string read_bytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

std::string jpeg_of(int width, int height, int channels, const std::vector<std::uint8_t>& pixels,
                    int quality) {
  std::string out;
  const auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), size);
  };
  EXPECT_NE(stbi_write_jpg_to_func(append, &out, width, height, channels, pixels.data(), quality),
            0);
  return out;
}

// An error of `code` whose message starts with the image's name and contains `part`.
void expect_error(const Result<Image>& result, ErrorCode code, const std::string& part,
                  const std::string& name = kName) {
  ASSERT_FALSE(result.has_value()) << "decoded " << result->width << " x " << result->height;
  EXPECT_EQ(result.error().code, code) << result.error().message;
  EXPECT_TRUE(result.error().message.starts_with(name)) << result.error().message;
  EXPECT_NE(result.error().message.find(part), std::string::npos) << result.error().message;
}

// Decodes in the child and in this process; both must give the same result.
Result<Image> decode_both(std::string_view bytes, ReadOptions options = {},
                          const std::string& name = kName) {
  options.isolate_decoder = true;
  auto isolated = decode_image(bytes, name, options);
  options.isolate_decoder = false;
  auto here = decode_image(bytes, name, options);
  EXPECT_EQ(isolated.has_value(), here.has_value());
  if (isolated && here) {
    EXPECT_EQ(isolated->width, here->width);
    EXPECT_EQ(isolated->height, here->height);
    EXPECT_TRUE(isolated->rgba == here->rgba) << "isolated and in-process pixels differ";
  } else if (!isolated && !here) {
    EXPECT_EQ(isolated.error().code, here.error().code);
    EXPECT_EQ(isolated.error().message, here.error().message);
  }
  return here;
}

// ---------------------------------------------------------------------------------------------
// PNG layouts: the decoded RGBA is what was encoded, expanded to four 8-bit channels.

TEST(ImageDecode, PngRgbaRoundTrips) {
  const int width = 37, height = 23;  // odd sizes: no row padding assumptions
  const auto rgba = random_bytes(width * height * 4, 1);
  auto image = decode_both(encode_png(width, height, rgba));
  ASSERT_TRUE(image.has_value()) << image.error().message;
  EXPECT_EQ(image->name, kName);
  EXPECT_EQ(image->width, width);
  EXPECT_EQ(image->height, height);
  EXPECT_TRUE(image->rgba == rgba);
}

TEST(ImageDecode, RowsStartAtTheTop) {
  std::vector<std::uint8_t> rgba(2 * 2 * 4, 0);
  rgba[0] = 255;  // top-left red
  rgba[3] = 255;
  auto image = decode_both(encode_png(2, 2, rgba));
  ASSERT_TRUE(image.has_value()) << image.error().message;
  EXPECT_EQ(image->rgba[0], 255);
  EXPECT_EQ(image->rgba[8], 0);  // bottom-left stays black
}

TEST(ImageDecode, PngRgbGetsOpaqueAlpha) {
  const int width = 16, height = 9;
  const auto rgb = random_bytes(width * height * 3, 2);
  auto image = decode_both(encode_png_samples(width, height, {8, 2, "", ""}, rgb));
  ASSERT_TRUE(image.has_value()) << image.error().message;
  ASSERT_EQ(image->rgba.size(), std::size_t(width * height * 4));
  for (int i = 0; i < width * height; ++i) {
    for (int c = 0; c < 3; ++c) ASSERT_EQ(image->rgba[i * 4 + c], rgb[i * 3 + c]) << i;
    ASSERT_EQ(image->rgba[i * 4 + 3], 255) << i;
  }
}

TEST(ImageDecode, PngGreyAndGreyAlphaExpandToRgba) {
  const int width = 11, height = 5;
  const auto grey = random_bytes(width * height, 3);
  auto image = decode_both(encode_png_samples(width, height, {8, 0, "", ""}, grey));
  ASSERT_TRUE(image.has_value()) << image.error().message;
  for (int i = 0; i < width * height; ++i) {
    for (int c = 0; c < 3; ++c) ASSERT_EQ(image->rgba[i * 4 + c], grey[i]) << i;
    ASSERT_EQ(image->rgba[i * 4 + 3], 255) << i;
  }
  const auto grey_alpha = random_bytes(width * height * 2, 4);
  image = decode_both(encode_png_samples(width, height, {8, 4, "", ""}, grey_alpha));
  ASSERT_TRUE(image.has_value()) << image.error().message;
  for (int i = 0; i < width * height; ++i) {
    for (int c = 0; c < 3; ++c) ASSERT_EQ(image->rgba[i * 4 + c], grey_alpha[i * 2]) << i;
    ASSERT_EQ(image->rgba[i * 4 + 3], grey_alpha[i * 2 + 1]) << i;
  }
}

TEST(ImageDecode, OneBitGreyScalesToFullRange) {
  const int width = 10, height = 3;  // 10 bits per row: 2 bytes, the last 6 bits padding
  const std::vector<std::uint8_t> rows = {0b10110000, 0b01000000, 0b01001111,
                                          0b11000000, 0b11111111, 0b11000000};
  auto image = decode_both(encode_png_samples(width, height, {1, 0, "", ""}, rows));
  ASSERT_TRUE(image.has_value()) << image.error().message;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const bool set = (rows[y * 2 + x / 8] >> (7 - x % 8)) & 1;
      ASSERT_EQ(image->rgba[(y * width + x) * 4], set ? 255 : 0) << x << "," << y;
    }
  }
}

TEST(ImageDecode, PaletteWithTransparencyExpandsToRgba) {
  const int width = 9, height = 7, entries = 5;
  const auto palette_bytes = random_bytes(entries * 3, 5);
  const std::string palette(palette_bytes.begin(), palette_bytes.end());
  const std::string alpha = {'\x00', '\x80'};  // entries 2..4 are opaque (no tRNS value)
  std::vector<std::uint8_t> indices(width * height);
  for (int i = 0; i < width * height; ++i) indices[i] = static_cast<std::uint8_t>(i * 7 % entries);
  auto image = decode_both(encode_png_samples(width, height, {8, 3, palette, alpha}, indices));
  ASSERT_TRUE(image.has_value()) << image.error().message;
  for (int i = 0; i < width * height; ++i) {
    const int entry = indices[i];
    for (int c = 0; c < 3; ++c) ASSERT_EQ(image->rgba[i * 4 + c], palette_bytes[entry * 3 + c]);
    const int expected_alpha = entry < 2 ? static_cast<std::uint8_t>(alpha[entry]) : 255;
    ASSERT_EQ(image->rgba[i * 4 + 3], expected_alpha) << i;
  }
}

TEST(ImageDecode, SixteenBitPngKeepsTheHighByte) {
  const int width = 6, height = 4;
  const auto samples = random_bytes(width * height * 4 * 2, 6);  // RGBA16, big-endian
  auto image = decode_both(encode_png_samples(width, height, {16, 6, "", ""}, samples));
  ASSERT_TRUE(image.has_value()) << image.error().message;
  ASSERT_EQ(image->rgba.size(), std::size_t(width * height * 4));
  for (std::size_t i = 0; i < image->rgba.size(); ++i) {
    ASSERT_EQ(image->rgba[i], samples[i * 2]) << i;  // the high byte of each sample
  }
}

// An Adam7-interlaced RGBA8 PNG (PNG spec section 8.2): seven passes of sub-images, each row
// with filter None; a pass without columns has no rows.
std::string interlaced_png(int width, int height, const std::vector<std::uint8_t>& rgba) {
  constexpr int kPasses[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                 {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
  std::string raw;
  for (const auto& [x0, y0, dx, dy] : kPasses) {
    if (x0 >= width) continue;
    for (int y = y0; y < height; y += dy) {
      raw.push_back('\0');
      for (int x = x0; x < width; x += dx) {
        raw.append(reinterpret_cast<const char*>(&rgba[(y * width + x) * 4]), 4);
      }
    }
  }
  std::string png(testing::kPngSignature);
  png += testing::png_chunk("IHDR", testing::png_ihdr(width, height, 8, 6, 1));
  png += testing::png_chunk("IDAT", testing::zlib_stored(raw));
  png += testing::png_chunk("IEND", "");
  return png;
}

TEST(ImageDecode, InterlacedPngRoundTrips) {
  const int width = 13, height = 11;
  const auto rgba = random_bytes(width * height * 4, 21);
  auto image = decode_both(interlaced_png(width, height, rgba));
  ASSERT_TRUE(image.has_value()) << image.error().message;
  EXPECT_TRUE(image->rgba == rgba);
}

TEST(ImageDecode, BytesAfterIendAreIgnored) {
  const auto rgba = random_bytes(4 * 4 * 4, 7);
  auto image = decode_both(encode_png(4, 4, rgba) + "trailing bytes");
  ASSERT_TRUE(image.has_value()) << image.error().message;
  EXPECT_TRUE(image->rgba == rgba);
}

// ---------------------------------------------------------------------------------------------
// JPEG.

TEST(ImageDecode, JpegDecodesCloseToWhatWasEncoded) {
  // 8x8-aligned flat blocks at quality 100 (no chroma subsampling): only rounding is lost.
  const int width = 48, height = 32;
  std::vector<std::uint8_t> rgb(width * height * 3);
  const auto colours = random_bytes(6 * 4 * 3, 8);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const int block = (y / 8) * 6 + x / 8;
      for (int c = 0; c < 3; ++c) rgb[(y * width + x) * 3 + c] = colours[block * 3 + c];
    }
  }
  const std::string jpeg = jpeg_of(width, height, 3, rgb, 100);
  auto image = decode_both(jpeg);
  ASSERT_TRUE(image.has_value()) << image.error().message;
  ASSERT_EQ(image->width, width);
  ASSERT_EQ(image->height, height);
  int worst = 0;
  for (int i = 0; i < width * height; ++i) {
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(image->rgba[i * 4 + c] - rgb[i * 3 + c]));
    }
    ASSERT_EQ(image->rgba[i * 4 + 3], 255);
  }
  EXPECT_LE(worst, 6);
}

TEST(ImageDecode, GreyJpegHasEqualChannels) {
  const int width = 16, height = 16;
  std::vector<std::uint8_t> grey(width * height);
  for (int i = 0; i < width * height; ++i) grey[i] = static_cast<std::uint8_t>(i);
  auto image = decode_both(jpeg_of(width, height, 1, grey, 90));
  ASSERT_TRUE(image.has_value()) << image.error().message;
  for (int i = 0; i < width * height; ++i) {
    ASSERT_EQ(image->rgba[i * 4], image->rgba[i * 4 + 1]);
    ASSERT_EQ(image->rgba[i * 4], image->rgba[i * 4 + 2]);
    ASSERT_LE(std::abs(image->rgba[i * 4] - grey[i]), 8) << i;
  }
}

// Offset of the first `marker` segment (0xFF, marker) in a JPEG.
std::size_t marker_at(const std::string& jpeg, std::uint8_t marker) {
  for (std::size_t at = 2; at + 1 < jpeg.size(); ++at) {
    if (static_cast<std::uint8_t>(jpeg[at]) == 0xFF &&
        static_cast<std::uint8_t>(jpeg[at + 1]) == marker) {
      return at;
    }
  }
  return std::string::npos;
}

TEST(ImageDecode, CorruptJpegIsBadInput) {
  const std::string jpeg = jpeg_of(16, 16, 3, random_bytes(16 * 16 * 3, 9), 80);
  // Cut before its frame header: our header reader refuses it.
  const std::size_t frame = marker_at(jpeg, 0xC0);
  ASSERT_NE(frame, std::string::npos);
  expect_error(decode_both(jpeg.substr(0, frame)), ErrorCode::kBadInput, "frame header");
  // A Huffman table of an impossible class: stb's reason is in the message.
  std::string bad_table = jpeg;
  const std::size_t table = marker_at(jpeg, 0xC4);
  ASSERT_NE(table, std::string::npos);
  bad_table[table + 4] = '\x7F';  // table class 7 (the table follows the frame header)
  expect_error(decode_both(bad_table), ErrorCode::kBadInput, "JPEG: decoding failed (");
  // Scan data before any frame header.
  expect_error(decode_both(std::string("\xFF\xD8\xFF\xDA\x00\x02", 6)), ErrorCode::kBadInput,
               "before the frame header");
}

TEST(ImageDecode, ReasonsAreTheFormatsOwn) {
  // stbi_info_from_memory would say "unknown image type" and stbi_load_from_memory leaves its
  // PNG probe's "bad png sig" on a JPEG that fails without a reason: neither may show.
  std::string png(testing::kPngSignature);
  png += testing::png_chunk("IHDR", testing::png_ihdr(4, 4, 3, 0));  // bit depth 3
  png += testing::png_chunk("IEND", "");
  expect_error(decode_both(png), ErrorCode::kBadInput,
               "PNG: reading the header failed (1/2/4/8/16-bit only)");
  const std::string jpeg = jpeg_of(16, 16, 3, random_bytes(16 * 16 * 3, 22), 80);
  const std::size_t scan = marker_at(jpeg, 0xDA);
  ASSERT_NE(scan, std::string::npos);
  for (std::size_t cut = scan; cut < jpeg.size(); ++cut) {
    auto result = decode_image(jpeg.substr(0, cut), kName, options_for(false));
    if (result) continue;
    EXPECT_EQ(result.error().code, ErrorCode::kBadInput) << result.error().message;
    EXPECT_EQ(result.error().message.find("png sig"), std::string::npos) << result.error().message;
    EXPECT_EQ(result.error().message.find("unknown image type"), std::string::npos);
  }
}

TEST(ImageDecode, OversizedHuffmanTableIsRefusedBeforeStb) {
  // stb_image 2.27 would write past its 257-entry code-size array (found by the ASan/UBSan
  // build of ByteFlipsNeverCrashAndIsolationAgrees); the table is refused before it runs.
  const std::string jpeg = jpeg_of(16, 16, 3, random_bytes(16 * 16 * 3, 23), 80);
  const std::size_t table = marker_at(jpeg, 0xC4);
  ASSERT_NE(table, std::string::npos);
  std::string oversized = jpeg;
  for (int bits = 1; bits <= 16; ++bits) oversized[table + 4 + bits] = '\x11';  // 272 codes
  expect_error(decode_both(oversized), ErrorCode::kBadInput,
               "a Huffman table (DHT at byte " + std::to_string(table) + ") has 272 codes");
  // The same table after the first scan (where progressive JPEGs keep theirs) is found too.
  const std::size_t end = jpeg.size() - 2;  // before EOI
  const std::string dht = oversized.substr(
      table, 2 + ((std::uint8_t(jpeg[table + 2]) << 8) | std::uint8_t(jpeg[table + 3])));
  const std::string late = jpeg.substr(0, end) + dht + jpeg.substr(end);
  expect_error(decode_both(late), ErrorCode::kBadInput, "has 272 codes, more than 256");
}

TEST(ImageDecode, UnsupportedJpegProcessesAreNamed) {
  const std::string jpeg = jpeg_of(16, 16, 3, random_bytes(16 * 16 * 3, 10), 80);
  const std::size_t frame = marker_at(jpeg, 0xC0);
  ASSERT_NE(frame, std::string::npos);
  std::string arithmetic = jpeg;
  arithmetic[frame + 1] = '\xC9';
  expect_error(decode_both(arithmetic), ErrorCode::kUnsupported, "arithmetic-coded JPEG");
  std::string lossless = jpeg;
  lossless[frame + 1] = '\xC3';
  expect_error(decode_both(lossless), ErrorCode::kUnsupported, "lossless JPEG");
  std::string twelve_bit = jpeg;
  twelve_bit[frame + 4] = 12;
  expect_error(decode_both(twelve_bit), ErrorCode::kUnsupported, "12-bit JPEG");
}

// ---------------------------------------------------------------------------------------------
// Hostile PNGs: the size is refused from the header, before any pixel is decoded.

// A PNG whose IHDR claims `width` x `height` RGBA pixels followed by a small valid zlib stream.
std::string claimed_png(std::uint32_t width, std::uint32_t height) {
  std::string png(testing::kPngSignature);
  png += testing::png_chunk("IHDR", testing::png_ihdr(width, height, 8, 6));
  png += testing::png_chunk("IDAT", testing::zlib_stored(std::string(32, '\0')));
  png += testing::png_chunk("IEND", "");
  return png;
}

TEST(ImageDecode, DecompressionBombIsRefusedFromItsHeader) {
  const std::string bomb = claimed_png(60000, 60000);
  EXPECT_LT(bomb.size(), 120u);
  for (const bool isolated : {true, false}) {
    auto result = decode_image(bomb, kName, options_for(isolated));
    expect_error(result, ErrorCode::kLimitExceeded,
                 "claims 60000 x 60000 pixels, over the limit of 67108864 (max_image_pixels)");
  }
}

TEST(ImageDecode, SidesOverTheLargestAreRefused) {
  expect_error(decode_both(claimed_png(70000, 1)), ErrorCode::kLimitExceeded,
               "claims 70000 x 1 pixels, over the largest side");
  expect_error(decode_both(claimed_png(0x7FFFFFFF, 0x7FFFFFFF)), ErrorCode::kLimitExceeded,
               "2147483647 x 2147483647");
  expect_error(decode_both(claimed_png(0, 5)), ErrorCode::kBadInput, "claims 0 x 5 pixels");
}

TEST(ImageDecode, CustomPixelLimitIsHonoured) {
  const std::string png = encode_png(64, 64, random_bytes(64 * 64 * 4, 11));
  ReadOptions options;
  options.max_image_pixels = 64 * 64 - 1;
  expect_error(decode_both(png, options), ErrorCode::kLimitExceeded,
               "claims 64 x 64 pixels, over the limit of 4095 (max_image_pixels)");
  options.max_image_pixels = 64 * 64;
  EXPECT_TRUE(decode_both(png, options).has_value());
}

TEST(ImageDecode, JpegPixelLimitIsHonoured) {
  const std::string jpeg = jpeg_of(40, 24, 3, random_bytes(40 * 24 * 3, 12), 80);
  ReadOptions options;
  options.max_image_pixels = 40 * 24 - 1;
  expect_error(decode_both(jpeg, options), ErrorCode::kLimitExceeded, "claims 40 x 24 pixels");
}

TEST(ImageDecode, TruncatedPngIsBadInputAtEveryCut) {
  const std::string png = encode_png(20, 20, random_bytes(20 * 20 * 4, 13));
  // The IDAT starts at 33 (signature 8, IHDR 25); IEND is the last 12 bytes. Cuts within
  // IEND's CRC decode (stb checks no CRC and stops at IEND's type), so the last cut is there.
  for (const std::size_t cut :
       {std::size_t{0}, std::size_t{4}, std::size_t{8}, std::size_t{20}, std::size_t{33},
        std::size_t{41}, png.size() / 2, png.size() - 13, png.size() - 12, png.size() - 5}) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    auto result = decode_both(png.substr(0, cut));
    ASSERT_FALSE(result.has_value());
    EXPECT_EQ(result.error().code, ErrorCode::kBadInput) << result.error().message;
    EXPECT_TRUE(result.error().message.starts_with(kName)) << result.error().message;
  }
}

TEST(ImageDecode, GarbageAfterAValidHeaderIsBadInput) {
  const std::string png = encode_png(20, 20, random_bytes(20 * 20 * 4, 14));
  const auto garbage = random_bytes(200, 15);
  std::string mangled = png.substr(0, 33) + std::string(garbage.begin(), garbage.end());
  expect_error(decode_both(mangled), ErrorCode::kBadInput, "corrupt PNG");
  // A well-formed IDAT chunk whose zlib data is garbage: stb's inflate reason.
  std::string png_bad_zlib(testing::kPngSignature);
  png_bad_zlib += testing::png_chunk("IHDR", testing::png_ihdr(20, 20, 8, 6));
  png_bad_zlib += testing::png_chunk("IDAT", std::string(garbage.begin(), garbage.end()));
  png_bad_zlib += testing::png_chunk("IEND", "");
  expect_error(decode_both(png_bad_zlib), ErrorCode::kBadInput, "PNG: decoding failed (");
}

TEST(ImageDecode, ByteFlipsNeverCrashAndIsolationAgrees) {
  const std::string png = encode_png(12, 12, random_bytes(12 * 12 * 4, 16));
  const std::string jpeg = jpeg_of(16, 16, 3, random_bytes(16 * 16 * 3, 17), 80);
  std::mt19937 random(18);
  for (int run = 0; run < 60; ++run) {
    std::string bytes = run % 2 == 0 ? png : jpeg;
    for (int flip = 0; flip < 3; ++flip) {
      bytes[random() % bytes.size()] = static_cast<char>(random());
    }
    auto result = decode_both(bytes);
    if (result) {
      EXPECT_EQ(result->rgba.size(), std::size_t(result->width) * result->height * 4);
    }
  }
}

TEST(ImageDecode, OtherFormatsAreUnsupportedAndNamed) {
  using namespace std::string_literals;
  const struct {
    std::string bytes;
    std::string looks_like;
  } cases[] = {
      {"GIF89a\x10\x00\x10\x00\x80\x00\x00"s, "a GIF image"},
      {"BM\x46\x00\x00\x00\x00\x00\x00\x00\x36\x00\x00\x00"s, "a BMP image"},
      {"RIFF\x24\x00\x00\x00WEBPVP8 "s, "a WebP image"},
      {"\xABKTX 20\xBB\r\n\x1A\n\x00\x00\x00\x00"s, "a KTX2 texture"},
      {"DDS \x7C\x00\x00\x00"s, "a DDS texture"},
      {"hello, world"s, "of an unknown format"},
      {"\x89PNX\r\n\x1A\n"s, "of an unknown format"},
  };
  for (const auto& each : cases) {
    expect_error(decode_both(each.bytes), ErrorCode::kUnsupported,
                 " is " + each.looks_like + "; only PNG and JPEG images are decoded");
  }
  expect_error(decode_both(""), ErrorCode::kBadInput, "is empty");
}

// ---------------------------------------------------------------------------------------------
// The child's limits and concurrency.

TEST(ImageDecode, ChildMemoryLimitIsLimitExceeded) {
  const std::string png = encode_png(1024, 1024, std::vector<std::uint8_t>(1024 * 1024 * 4, 7));
  ReadOptions options;
  options.decoder_memory_bytes = 1u << 20;  // less than the 4 MB of pixels
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer's allocator does not return null when mmap fails under the child's
  // address-space limit: it aborts, or stalls reporting it until the parent's deadline.
  GTEST_SKIP() << "the child's memory limit cannot be observed under AddressSanitizer";
#endif
  auto result = decode_image(png, kName, options);
  expect_error(result, ErrorCode::kLimitExceeded, "memory");
}

TEST(ImageDecode, InProcessDecodingIsReentrant) {
  // Threads decoding different failures at once each report their own stb reason.
  const std::string png = encode_png(20, 20, random_bytes(20 * 20 * 4, 19));
  std::string bad_zlib(png);
  bad_zlib[44] ^= 0x55;  // the stored block's LEN no longer matches NLEN
  const std::string jpeg = jpeg_of(16, 16, 3, random_bytes(16 * 16 * 3, 20), 80);
  std::string bad_table = jpeg;
  bad_table[marker_at(jpeg, 0xC4) + 4] = '\x7F';
  const std::vector<std::string> inputs = {png, bad_zlib, jpeg, bad_table};
  std::vector<std::string> expected;
  for (const auto& bytes : inputs) {
    auto result = decode_image(bytes, kName, options_for(false));
    expected.push_back(result ? "ok" : result.error().message);
  }
  ASSERT_NE(expected[1], "ok");
  ASSERT_NE(expected[3], "ok");
  std::vector<std::thread> threads;
  std::vector<int> mismatches(8, 0);
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      for (int run = 0; run < 200; ++run) {
        const std::size_t which = (t + run) % inputs.size();
        auto result = decode_image(inputs[which], kName, options_for(false));
        if ((result ? "ok" : result.error().message) != expected[which]) ++mismatches[t];
      }
    });
  }
  for (auto& thread : threads) thread.join();
  for (int t = 0; t < 8; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

// ---------------------------------------------------------------------------------------------
// Real textures from ../shared/data.

TEST(ImageDecode, AvocadoBaseColourDecodes) {
  BLUEDART_REQUIRE_SHARED(path, "gltf/Avocado/glTF/Avocado_baseColor.png");
  const std::string bytes = read_bytes(path);
  auto image = decode_both(bytes, {}, "image 0 'Avocado_baseColor.png'");
  ASSERT_TRUE(image.has_value()) << image.error().message;
  EXPECT_EQ(image->width, 2048);
  EXPECT_EQ(image->height, 2048);
  ASSERT_EQ(image->rgba.size(), std::size_t{2048} * 2048 * 4);
  for (std::size_t i = 3; i < image->rgba.size(); i += 4) ASSERT_EQ(image->rgba[i], 255);
}

TEST(ImageDecode, MilkTruckPaletteTextureDecodes) {
  BLUEDART_REQUIRE_SHARED(path, "gltf/CesiumMilkTruck/glTF/CesiumMilkTruck.png");
  const std::string bytes = read_bytes(path);
  auto image = decode_both(bytes, {}, "image 0 'CesiumMilkTruck.png'");
  ASSERT_TRUE(image.has_value()) << image.error().message;
  EXPECT_EQ(image->width, 2048);
  EXPECT_EQ(image->height, 2048);
  // A palette image: at most 256 distinct colours, and more than one.
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i < image->rgba.size(); i += 4) {
    colours.insert(std::uint32_t{image->rgba[i]} | std::uint32_t{image->rgba[i + 1]} << 8 |
                   std::uint32_t{image->rgba[i + 2]} << 16 |
                   std::uint32_t{image->rgba[i + 3]} << 24);
  }
  EXPECT_GT(colours.size(), 1u);
  EXPECT_LE(colours.size(), 256u);
}

}  // namespace
}  // namespace bluedart::core::io
