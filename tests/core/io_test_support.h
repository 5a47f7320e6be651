#pragma once
// Helpers shared by the glTF/Draco reader tests: file bytes, surface measures computed here
// (independently of core), and builders for tiny glTF assets made in code.

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "bluedart/core/mesh/mesh.h"

namespace bluedart::testing {

inline std::string file_bytes(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  std::ostringstream out;
  out << stream.rdbuf();
  return out.str();
}

inline std::string folder_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

inline double mesh_area(const core::TriangleMesh& mesh) {
  double area = 0.0;
  for (const auto& face : mesh.faces) {
    const Eigen::Vector3d& a = mesh.positions[face[0]];
    area += 0.5 * (mesh.positions[face[1]] - a).cross(mesh.positions[face[2]] - a).norm();
  }
  return area;
}

/// Bounding box of the vertices that faces reference (unreferenced ones are ignored).
inline Eigen::AlignedBox3d used_box(const core::TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto& face : mesh.faces) {
    for (auto vertex : face) box.extend(mesh.positions[vertex]);
  }
  return box;
}

inline std::string base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t at = 0;
  for (; at + 2 < bytes.size(); at += 3) {
    const std::uint32_t v = (std::uint8_t(bytes[at]) << 16) | (std::uint8_t(bytes[at + 1]) << 8) |
                            std::uint8_t(bytes[at + 2]);
    for (int shift = 18; shift >= 0; shift -= 6) out += kAlphabet[(v >> shift) & 63];
  }
  if (at < bytes.size()) {
    std::uint32_t v = std::uint8_t(bytes[at]) << 16;
    if (at + 1 < bytes.size()) v |= std::uint8_t(bytes[at + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += at + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

/// Appends the raw bytes of trivially copyable values.
template <class T>
void put(std::string& out, const std::vector<T>& values) {
  out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

inline void put_u32(std::string& out, std::uint32_t value) {
  out.append(reinterpret_cast<const char*>(&value), 4);
}

/// A GLB from a JSON text and a BIN payload (both padded here).
inline std::string make_glb(std::string json, std::string bin) {
  while (json.size() % 4) json += ' ';
  while (bin.size() % 4) bin += '\0';
  std::string glb;
  put_u32(glb, 0x46546C67);
  put_u32(glb, 2);
  put_u32(glb, std::uint32_t(12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size())));
  put_u32(glb, std::uint32_t(json.size()));
  put_u32(glb, 0x4E4F534A);
  glb += json;
  if (!bin.empty()) {
    put_u32(glb, std::uint32_t(bin.size()));
    put_u32(glb, 0x004E4942);
    glb += bin;
  }
  return glb;
}

inline std::string data_uri(const std::string& bin) {
  return "data:application/octet-stream;base64," + base64(bin);
}

}  // namespace bluedart::testing
