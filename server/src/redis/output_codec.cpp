#include "redis/output_codec.h"

#include <cstdint>
#include <cstring>

#include <nlohmann/json.hpp>

#include "bluedart/proto/error.h"

namespace bluedart::server::detail {
namespace {

// Layout 4 adds the output kind and a mesh job's triangles after the materials; layout 3 adds
// the point set's barycentrics, texture coordinates, colours and materials after its source
// faces; layout 2 adds the spectrum figure after the spectrum document. Layouts 1 to 3 are
// still read, so outputs stored by an older node stay readable.
constexpr std::string_view kMagic = "BDOUT4";
constexpr std::string_view kMagicWithoutMesh = "BDOUT3";
constexpr std::string_view kMagicWithoutAttributes = "BDOUT2";
constexpr std::string_view kMagicWithoutSvg = "BDOUT1";

class Writer {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&value), sizeof value);
  }
  void put_text(std::string_view text) {
    put(static_cast<std::uint64_t>(text.size()));
    out_.append(text);
  }
  template <class T>
  void put_vector(const std::vector<T>& values) {
    put(static_cast<std::uint64_t>(values.size()));
    out_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  template <class T>
  bool get(T& value) {
    if (bytes_.size() - at_ < sizeof value) return false;
    std::memcpy(&value, bytes_.data() + at_, sizeof value);
    at_ += sizeof value;
    return true;
  }
  bool get_text(std::string& text) {
    std::uint64_t size = 0;
    if (!get(size) || size > bytes_.size() - at_) return false;
    text.assign(bytes_.data() + at_, size);
    at_ += size;
    return true;
  }
  template <class T>
  bool get_vector(std::vector<T>& values) {
    std::uint64_t count = 0;
    if (!get(count) || count > (bytes_.size() - at_) / sizeof(T)) return false;
    values.resize(count);
    std::memcpy(values.data(), bytes_.data() + at_, count * sizeof(T));
    at_ += count * sizeof(T);
    return true;
  }
  bool at_end() const { return at_ == bytes_.size(); }

 private:
  std::string_view bytes_;
  std::size_t at_ = 0;
};

// Fixed-size Eigen vectors as their scalars in a row, and back (the caller checks that the
// count of scalars is a multiple of the size).
template <class Vector>
std::vector<typename Vector::Scalar> flatten(const std::vector<Vector>& vectors) {
  std::vector<typename Vector::Scalar> flat;
  flat.reserve(vectors.size() * Vector::SizeAtCompileTime);
  for (const Vector& v : vectors) flat.insert(flat.end(), v.data(), v.data() + v.size());
  return flat;
}

template <class Vector>
std::vector<Vector> unflatten(const std::vector<typename Vector::Scalar>& flat) {
  constexpr std::size_t kSize = Vector::SizeAtCompileTime;
  std::vector<Vector> vectors(flat.size() / kSize);
  for (std::size_t i = 0; i < vectors.size(); ++i) {
    vectors[i] = Eigen::Map<const Vector>(flat.data() + kSize * i);
  }
  return vectors;
}

}  // namespace

std::string encode_output(const JobOutput& output) {
  Writer writer;
  writer.put_text(kMagic);
  writer.put(static_cast<std::uint8_t>(output.format));
  writer.put_text(output.encoded);
  writer.put(static_cast<std::uint8_t>(output.spectrum_json.has_value()));
  writer.put_text(output.spectrum_json.value_or(""));
  writer.put(static_cast<std::uint8_t>(output.spectrum_svg.has_value()));
  writer.put_text(output.spectrum_svg.value_or(""));
  writer.put_text(proto::to_text(proto::to_json(output.summary)));
  writer.put(output.timings);
  writer.put(static_cast<std::uint64_t>(output.metadata.size()));
  for (const auto& [key, value] : output.metadata) {
    writer.put_text(key);
    writer.put_text(value);
  }
  writer.put_vector(flatten(output.points.positions));
  writer.put_vector(flatten(output.points.normals));
  writer.put_vector(output.points.classes);
  writer.put_vector(output.points.radii);
  writer.put_vector(output.points.source_faces);
  writer.put_vector(flatten(output.points.barycentrics));
  writer.put_vector(flatten(output.points.texcoords));
  writer.put_vector(flatten(output.points.colors));
  writer.put_vector(output.points.materials);
  writer.put(static_cast<std::uint8_t>(output.output));
  std::vector<core::VertexIndex> corners;
  corners.reserve(3 * output.faces.size());
  for (const auto& face : output.faces) corners.insert(corners.end(), face.begin(), face.end());
  writer.put_vector(corners);
  return writer.take();
}

std::expected<JobOutput, std::string> decode_output(std::string_view bytes) {
  Reader reader(bytes);
  JobOutput output;
  std::string magic;
  if (!reader.get_text(magic) || (magic != kMagic && magic != kMagicWithoutMesh &&
                                  magic != kMagicWithoutAttributes && magic != kMagicWithoutSvg)) {
    return std::unexpected("stored job output has an unknown layout");
  }
  std::uint8_t format = 0;
  std::uint8_t has_spectrum = 0;
  std::string spectrum;
  std::string summary;
  std::uint64_t metadata_count = 0;
  std::vector<double> positions;
  std::vector<double> normals;
  std::uint8_t has_svg = 0;
  std::string svg;
  bool ok = reader.get(format) && reader.get_text(output.encoded) && reader.get(has_spectrum) &&
            reader.get_text(spectrum);
  if (ok && magic != kMagicWithoutSvg) ok = reader.get(has_svg) && reader.get_text(svg);
  ok = ok && reader.get_text(summary) && reader.get(output.timings) && reader.get(metadata_count);
  for (std::uint64_t i = 0; ok && i < metadata_count; ++i) {
    std::string key;
    std::string value;
    ok = reader.get_text(key) && reader.get_text(value);
    if (ok) output.metadata.emplace(std::move(key), std::move(value));
  }
  ok = ok && reader.get_vector(positions) && reader.get_vector(normals) &&
       reader.get_vector(output.points.classes) && reader.get_vector(output.points.radii) &&
       reader.get_vector(output.points.source_faces);
  std::vector<float> barycentrics;
  std::vector<float> texcoords;
  std::vector<float> colors;
  if (ok && (magic == kMagic || magic == kMagicWithoutMesh)) {
    ok = reader.get_vector(barycentrics) && reader.get_vector(texcoords) &&
         reader.get_vector(colors) && reader.get_vector(output.points.materials);
  }
  std::uint8_t kind = 0;
  std::vector<core::VertexIndex> corners;
  if (ok && magic == kMagic) ok = reader.get(kind) && reader.get_vector(corners);
  ok = ok && reader.at_end();
  if (!ok || positions.size() % 3 != 0 || normals.size() % 3 != 0 || barycentrics.size() % 3 != 0 ||
      texcoords.size() % 2 != 0 || colors.size() % 4 != 0 || corners.size() % 3 != 0) {
    return std::unexpected("stored job output is truncated or inconsistent");
  }
  // Every field empty or one value per point, as the point-set writers require.
  const std::size_t count = positions.size() / 3;
  for (const std::size_t size :
       {normals.size() / 3, output.points.classes.size(), output.points.radii.size(),
        output.points.source_faces.size(), barycentrics.size() / 3, texcoords.size() / 2,
        colors.size() / 4, output.points.materials.size()}) {
    if (size != 0 && size != count) {
      return std::unexpected("stored job output has point fields of different lengths");
    }
  }
  if (format > static_cast<std::uint8_t>(proto::OutputFormat::kOff)) {
    return std::unexpected("stored job output has an unknown format");
  }
  if (kind > static_cast<std::uint8_t>(proto::OutputKind::kMesh)) {
    return std::unexpected("stored job output has an unknown output kind");
  }
  output.format = static_cast<proto::OutputFormat>(format);
  output.output = static_cast<proto::OutputKind>(kind);
  if (!proto::can_encode(output.output, output.format)) {
    return std::unexpected("stored job output has a format its output kind cannot take");
  }
  if (output.output == proto::OutputKind::kPoints && !corners.empty()) {
    return std::unexpected("stored job output has triangles but is a point-set job's");
  }
  output.faces.resize(corners.size() / 3);
  for (std::size_t f = 0; f < output.faces.size(); ++f) {
    for (std::size_t k = 0; k < 3; ++k) {
      if (corners[3 * f + k] >= count) {
        return std::unexpected("stored job output has a triangle corner out of range");
      }
      output.faces[f][k] = corners[3 * f + k];
    }
  }
  if (has_spectrum != 0) output.spectrum_json = std::move(spectrum);
  if (has_svg != 0) output.spectrum_svg = std::move(svg);
  const nlohmann::json summary_json = nlohmann::json::parse(summary, nullptr, false);
  auto parsed = proto::result_summary_from_json(summary_json, "result");
  if (!parsed) return std::unexpected("stored job summary: " + parsed.error().message);
  output.summary = std::move(*parsed);
  output.points.positions = unflatten<Eigen::Vector3d>(positions);
  output.points.normals = unflatten<Eigen::Vector3d>(normals);
  output.points.barycentrics = unflatten<Eigen::Vector3f>(barycentrics);
  output.points.texcoords = unflatten<Eigen::Vector2f>(texcoords);
  output.points.colors = unflatten<Eigen::Vector4f>(colors);
  return output;
}

}  // namespace bluedart::server::detail
