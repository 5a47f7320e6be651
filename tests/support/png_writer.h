#pragma once
// Minimal PNG encoder for tests: the tests make their own textures (and crafted images) instead
// of shipping binary files. Dependency-free: the zlib stream uses stored (uncompressed) deflate
// blocks (RFC 1951 section 3.2.4), so files are a little larger than the pixels; every scanline
// has filter type 0 (None). Any PNG layout the tests need (grey, palette, 16-bit, interlace
// flag) goes through encode_png_samples; encode_png is the common RGBA8 case.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace bluedart::testing {

/// CRC-32 (ISO 3309, the polynomial PNG uses) of `bytes`.
inline std::uint32_t png_crc32(std::string_view bytes) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> entries{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      entries[n] = c;
    }
    return entries;
  }();
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char byte : bytes) {
    crc = table[(crc ^ static_cast<std::uint8_t>(byte)) & 0xFFu] ^ (crc >> 8);
  }
  return crc ^ 0xFFFFFFFFu;
}

/// Appends `value` as 4 big-endian bytes (PNG's integer layout).
inline void png_put_u32(std::string& out, std::uint32_t value) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>(value >> shift));
}

/// One chunk: length, type, data, CRC over type and data.
inline std::string png_chunk(std::string_view type, std::string_view data) {
  std::string chunk;
  png_put_u32(chunk, static_cast<std::uint32_t>(data.size()));
  std::string body(type);
  body.append(data);
  chunk += body;
  png_put_u32(chunk, png_crc32(body));
  return chunk;
}

/// A zlib stream (RFC 1950) holding `data` in stored deflate blocks of at most 65535 bytes.
inline std::string zlib_stored(std::string_view data) {
  std::string out = {'\x78', '\x01'};  // deflate, 32 KiB window; 0x7801 is a multiple of 31
  std::size_t at = 0;
  do {
    const std::size_t length = std::min<std::size_t>(65535, data.size() - at);
    const bool last = at + length == data.size();
    out.push_back(last ? '\x01' : '\x00');  // BFINAL, BTYPE 00 (stored)
    const auto len16 = static_cast<std::uint16_t>(length);
    const auto nlen16 = static_cast<std::uint16_t>(~len16);
    out.push_back(static_cast<char>(len16 & 0xFF));
    out.push_back(static_cast<char>(len16 >> 8));
    out.push_back(static_cast<char>(nlen16 & 0xFF));
    out.push_back(static_cast<char>(nlen16 >> 8));
    out.append(data.substr(at, length));
    at += length;
  } while (at < data.size());
  std::uint32_t a = 1, b = 0;  // Adler-32 of the uncompressed data
  for (const char byte : data) {
    a = (a + static_cast<std::uint8_t>(byte)) % 65521u;
    b = (b + a) % 65521u;
  }
  png_put_u32(out, (b << 16) | a);
  return out;
}

inline constexpr std::string_view kPngSignature{"\x89PNG\r\n\x1a\n", 8};

/// The IHDR chunk's 13 data bytes.
inline std::string png_ihdr(std::uint32_t width, std::uint32_t height, int bit_depth,
                            int color_type, int interlace = 0) {
  std::string data;
  png_put_u32(data, width);
  png_put_u32(data, height);
  data.push_back(static_cast<char>(bit_depth));
  data.push_back(static_cast<char>(color_type));
  data.push_back('\0');  // compression method 0
  data.push_back('\0');  // filter method 0
  data.push_back(static_cast<char>(interlace));
  return data;
}

/// Layout of encode_png_samples' input: PNG colour type (0 grey, 2 RGB, 3 palette, 4 grey +
/// alpha, 6 RGBA) and bits per sample (1, 2, 4, 8, 16; 16-bit samples big-endian).
struct PngLayout {
  int bit_depth = 8;
  int color_type = 6;
  std::string palette;       ///< PLTE data (RGB triples), colour type 3 only
  std::string transparency;  ///< tRNS data (alpha per palette entry), empty: none
};

/// A PNG of `width` x `height` whose rows are `samples`: packed rows as PNG stores them, without
/// the filter byte (each row ceil(width * channels * bit_depth / 8) bytes, top row first).
inline std::string encode_png_samples(int width, int height, const PngLayout& layout,
                                      const std::vector<std::uint8_t>& samples) {
  const int channels = layout.color_type == 0   ? 1
                       : layout.color_type == 2 ? 3
                       : layout.color_type == 3 ? 1
                       : layout.color_type == 4 ? 2
                                                : 4;
  const std::size_t row_bytes =
      (static_cast<std::size_t>(width) * channels * layout.bit_depth + 7) / 8;
  std::string raw;
  raw.reserve((row_bytes + 1) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    raw.push_back('\0');  // filter type None
    raw.append(reinterpret_cast<const char*>(samples.data()) + y * row_bytes, row_bytes);
  }
  std::string png(kPngSignature);
  png += png_chunk("IHDR",
                   png_ihdr(static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height),
                            layout.bit_depth, layout.color_type));
  if (!layout.palette.empty()) png += png_chunk("PLTE", layout.palette);
  if (!layout.transparency.empty()) png += png_chunk("tRNS", layout.transparency);
  png += png_chunk("IDAT", zlib_stored(raw));
  png += png_chunk("IEND", "");
  return png;
}

/// An 8-bit RGBA PNG of `width` x `height` pixels; `rgba` holds width * height * 4 bytes, rows
/// from the top (the layout of bluedart::core::Image).
inline std::string encode_png(int width, int height, const std::vector<std::uint8_t>& rgba) {
  return encode_png_samples(width, height, PngLayout{}, rgba);
}

}  // namespace bluedart::testing
