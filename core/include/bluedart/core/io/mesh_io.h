#pragma once
/// \file The one facade for mesh and point-set formats: bytes in, TriangleMesh or PointSet out,
/// and point sets back to bytes. Algorithms never see a format library's types.

#include <cstddef>
#include <map>
#include <string>
#include <string_view>

#include "bluedart/core/attributes/surface_attributes.h"
#include "bluedart/core/error.h"
#include "bluedart/core/mesh/attributed_mesh.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"

namespace bluedart::core::io {

/// Formats known to the facade. Input formats are sniffed from the bytes.
enum class Format {
  kUnknown,
  kObj,
  kPly,
  kOff,
  kGlb,    ///< binary glTF 2.0
  kGltf,   ///< glTF 2.0 JSON
  kDraco,  ///< raw Draco bitstream (.drc)
  kXyz,    ///< whitespace-separated x y z [nx ny nz] per line (points only)
};

/// Lower-case name of a format ("obj", "glb", ...).
std::string_view to_string(Format format);
/// Format from a file extension with or without the dot ("ply", ".glb"); kUnknown otherwise.
Format format_from_extension(std::string_view extension);
/// Guesses the format from the first bytes: "glTF" magic, "DRACO" magic, "ply" header, "OFF"
/// header, a JSON object with an "asset" key, else OBJ-like text. kUnknown for binary junk.
Format sniff_format(std::string_view bytes);

/// Limits and context for reading untrusted bytes.
struct ReadOptions {
  std::size_t max_input_bytes = std::size_t{1} << 30;  ///< reject larger inputs (bytes)
  std::size_t max_vertices = 50'000'000;               ///< reject meshes with more vertices
  std::size_t max_faces = 50'000'000;                  ///< reject meshes with more faces
  /// Folder in which a .gltf may open the external files it names (the CLI's sibling .bin
  /// files). Empty: every URI that is not an embedded data URI is refused.
  std::string base_directory;
  /// Draco streams are decoded in a child process under CPU and memory limits (libdraco
  /// trusts counts in the stream; docs/input_meshes.md says what a crafted stream costs).
  /// false: decode in this process (for fuzzing, whose coverage a child would not report).
  bool isolate_decoder = true;
  /// CPU seconds the Draco child may use (rounded to whole seconds, at least 1); 0: 1 s + 8 s
  /// per MB of input (headroom measured in docs/input_meshes.md).
  double decoder_cpu_seconds = 0;
  /// Memory (bytes) the Draco child may allocate; 0: 1 GiB + 1 KiB per byte of input.
  std::size_t decoder_memory_bytes = 0;
  /// Used when the bytes do not say what they are (kUnknown: sniff only).
  Format format_hint = Format::kUnknown;
  /// Read texture coordinates, vertex colours, materials and images (LoadedMesh::attributes);
  /// false: triangles only, as before the attribute stage.
  bool read_attributes = true;
  /// Images are decoded (PNG, JPEG) only with read_attributes, in a child process under the
  /// same kind of limits as Draco (`isolate_decoder`, `decoder_cpu_seconds`,
  /// `decoder_memory_bytes`; their defaults for images, when 0, are 2 s + 0.15 s per
  /// megapixel + 0.05 s per MB and 256 MiB + 24 B per pixel + 2 B per input byte). An image
  /// whose header claims more pixels than this is not decoded (its material falls back to the
  /// factor; the warning names it).
  std::size_t max_image_pixels = std::size_t{8192} * 8192;
  /// Threads for the readers' per-item decoding (binary PLY's fixed-size items; OBJ's lines):
  /// 0 is every core. The mesh read, and the first error, are the same for any count.
  unsigned threads = 0;
};

/// What a reader saw besides the triangles.
struct ReadReport {
  Format format = Format::kUnknown;
  std::size_t polygons_triangulated = 0;     ///< faces with more than 3 corners
  std::size_t skipped_point_primitives = 0;  ///< glTF POINTS primitives ignored
  std::size_t skipped_line_primitives = 0;   ///< glTF LINES/LINE_LOOP/LINE_STRIP ignored
  std::size_t instances = 0;                 ///< glTF mesh instances placed by nodes
};

/// A mesh as read, before check_mesh, and what it carries besides triangles (per reader
/// triangle and vertex: the numbering of `mesh`).
struct LoadedMesh {
  TriangleMesh mesh;
  ReadReport report;
  SurfaceAttributes attributes;
};

/// Reads a triangle mesh from bytes of any supported format. Errors: kBadInput (malformed,
/// with the line/offset or field), kUnsupported (format or required extension not decoded,
/// named), kLimitExceeded (a limit of `options`, named with its value).
Result<LoadedMesh> read_mesh(std::string_view bytes, const ReadOptions& options = {});
/// Reads a file and calls read_mesh; sets base_directory to the file's folder when empty.
Result<LoadedMesh> read_mesh_file(const std::string& path, ReadOptions options = {});

/// Reads a point set (PLY/XYZ/OBJ vertices, glTF POINTS, Draco point cloud; a mesh's vertices
/// are taken as points too). Attributes present in the file (normals, class, radius, and from
/// .glb and .drc also source face, barycentrics, texture coordinates, colour and material, as
/// docs/attributes.md "In the outputs" lists them) are kept: what write_points wrote reads back
/// exactly (floats bit-exact). Colours come back linear RGBA clamped to [0, 1].
Result<PointSet> read_points(std::string_view bytes, const ReadOptions& options = {});
/// File variant of read_points.
Result<PointSet> read_points_file(const std::string& path, ReadOptions options = {});

/// Metadata written beside a point set (glTF `extras`, PLY comments). Values are JSON texts
/// for glTF ("1000", "\"seed\"", "0.75"); the PLY writer prints `comment key value`.
using Metadata = std::map<std::string, std::string>;

/// Encodes a point set: kPly (binary little-endian: x y z nx ny nz class radius red green blue
/// alpha texture_u texture_v face bary0 bary1 bary2 material), kGlb (one POINTS primitive,
/// POSITION/NORMAL/_CLASS/_RADIUS/COLOR_0/TEXCOORD_0/_FACE/_BARYCENTRIC/_MATERIAL), kDraco
/// (point cloud), kXyz (positions and normals). Each field is written only when non-empty;
/// source_faces only together with barycentrics. Encodings per format: docs/attributes.md.
/// Errors: kInvalidArgument (a field whose length differs from positions', naming it; values
/// that are not finite), kLimitExceeded (a material index >= 65535 in kGlb; too many points),
/// kUnsupported (another format).
Result<std::string> write_points(const PointSet& points, Format format,
                                 const Metadata& metadata = {});
/// Writes the encoded point set to a file. Errors: kIoError naming the path.
Result<void> write_points_file(const PointSet& points, const std::string& path, Format format,
                               const Metadata& metadata = {});

/// Encodes a mesh whose vertices carry point-set fields (the remesh stage's output): kGlb (one
/// TRIANGLES primitive with POSITION, NORMAL and the vertex fields write_points writes, under
/// the same names and encodings), kPly (binary little-endian vertex element as write_points,
/// then `face` with a uchar/uint32 vertex_indices list), kObj (`v`, `vn`, `vt` when present,
/// `f a/t/n`), kOff. Metadata as write_points (glTF extras, PLY and OBJ/OFF comments).
/// Errors: kInvalidArgument (a field's length, a face index out of range, values that are
/// not finite; named), kLimitExceeded (too many vertices or faces for the format),
/// kUnsupported (another format).
Result<std::string> write_mesh(const AttributedMesh& mesh, Format format,
                               const Metadata& metadata = {});
/// Writes the encoded mesh to a file. Errors: kIoError naming the path.
Result<void> write_mesh_file(const AttributedMesh& mesh, const std::string& path, Format format,
                             const Metadata& metadata = {});

/// Encodes a triangle mesh as OBJ text (`v x y z` with 17 significant digits, so positions
/// read back bit-identical; `f a b c`, 1-based). For sending built-in shapes and for tests.
std::string write_mesh_obj(const TriangleMesh& mesh);

/// Reads a whole file into memory, refusing files over `max_bytes`. Errors name the path.
Result<std::string> read_file_bytes(const std::string& path, std::size_t max_bytes);

}  // namespace bluedart::core::io
