#include "longest_edge_bisection.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <random>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

namespace bluedart::core::detail {
namespace {

constexpr std::uint32_t kNoFace = std::numeric_limits<std::uint32_t>::max();

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (std::uint64_t(std::min(a, b)) << 32) | std::uint64_t(std::max(a, b));
}

class Bisector {
 public:
  Bisector(const TriangleMesh& mesh, const BisectionOptions& options)
      : options_(options), random_(options.seed) {
    out_.mesh.positions = mesh.positions;
    out_.mesh.faces.reserve(mesh.faces.size() * 2);
    edges_.reserve(mesh.faces.size() * 2);
    for (FaceIndex f = 0; f < mesh.faces.size(); ++f) add_face(mesh.faces[f], f);
  }

  SubdividedMesh run() {
    const double limit = options_.max_edge_length * options_.max_edge_length;
    // Faces appended by the cuts are visited in turn, so the loop ends when none is too long.
    for (std::uint32_t f = 0; f < out_.mesh.faces.size() && !out_.budget_limited; ++f) {
      while (alive_[f] && !out_.budget_limited) {
        const auto [a, b] = longest_edge(f);
        if (!(squared_length(a, b) > limit)) break;
        bisect(f);
      }
    }
    flip_to_delaunay();
    // Keep the live faces only.
    std::size_t kept = 0;
    for (std::size_t f = 0; f < out_.mesh.faces.size(); ++f) {
      if (!alive_[f]) continue;
      out_.mesh.faces[kept] = out_.mesh.faces[f];
      out_.parent_face[kept] = out_.parent_face[f];
      ++kept;
    }
    out_.mesh.faces.resize(kept);
    out_.parent_face.resize(kept);
    return std::move(out_);
  }

 private:
  // Faces of an edge: two slots (a non-manifold edge's others are in more_).
  struct EdgeFaces {
    std::array<std::uint32_t, 2> face{kNoFace, kNoFace};
  };
  static const std::vector<std::uint32_t>& none() {
    static const std::vector<std::uint32_t> empty;
    return empty;
  }
  const std::vector<std::uint32_t>& more(std::uint64_t key) const {
    if (more_.empty()) return none();
    auto it = more_.find(key);
    return it == more_.end() ? none() : it->second;
  }

  double squared_length(std::uint32_t a, std::uint32_t b) const {
    return (out_.mesh.positions[a] - out_.mesh.positions[b]).squaredNorm();
  }

  // The longest edge of face f, ties broken by the edge key so that every face agrees.
  std::pair<std::uint32_t, std::uint32_t> longest_edge(std::uint32_t f) const {
    const auto& face = out_.mesh.faces[f];
    std::pair<std::uint32_t, std::uint32_t> best{face[0], face[1]};
    double best_length = squared_length(face[0], face[1]);
    for (int k = 1; k < 3; ++k) {
      const std::uint32_t a = face[k];
      const std::uint32_t b = face[(k + 1) % 3];
      const double length = squared_length(a, b);
      if (length > best_length ||
          (length == best_length && edge_key(a, b) > edge_key(best.first, best.second))) {
        best = {a, b};
        best_length = length;
      }
    }
    return best;
  }

  void add_face(const std::array<VertexIndex, 3>& face, FaceIndex parent) {
    const auto f = static_cast<std::uint32_t>(out_.mesh.faces.size());
    out_.mesh.faces.push_back(face);
    out_.parent_face.push_back(parent);
    alive_.push_back(1);
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t key = edge_key(face[k], face[(k + 1) % 3]);
      EdgeFaces& slot = edges_[key];
      if (slot.face[0] == kNoFace) {
        slot.face[0] = f;
      } else if (slot.face[1] == kNoFace) {
        slot.face[1] = f;
      } else {
        more_[key].push_back(f);
      }
    }
  }

  void remove_face(std::uint32_t f) {
    alive_[f] = 0;
    const auto& face = out_.mesh.faces[f];
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t key = edge_key(face[k], face[(k + 1) % 3]);
      auto it = edges_.find(key);
      EdgeFaces& slot = it->second;
      for (std::uint32_t& g : slot.face) {
        if (g == f) g = kNoFace;
      }
      bool others = false;
      if (!more_.empty()) {
        if (auto extra = more_.find(key); extra != more_.end()) {
          std::erase(extra->second, f);
          if (extra->second.empty()) more_.erase(extra);
          others = more_.contains(key);
        }
      }
      if (slot.face[0] == kNoFace && slot.face[1] == kNoFace && !others) edges_.erase(it);
    }
  }

  // Some live face across edge (a, b) from f whose longest edge is not (a, b), or kNoFace.
  std::uint32_t blocking_neighbour(std::uint32_t f, std::uint32_t a, std::uint32_t b) const {
    const EdgeFaces& slot = edges_.at(edge_key(a, b));
    const std::uint64_t key = edge_key(a, b);
    auto blocks = [&](std::uint32_t g) {
      if (g == kNoFace || g == f) return false;
      const auto [c, d] = longest_edge(g);
      return edge_key(c, d) != key;
    };
    for (const std::uint32_t g : slot.face) {
      if (blocks(g)) return g;
    }
    for (const std::uint32_t g : more(key)) {
      if (blocks(g)) return g;
    }
    return kNoFace;
  }

  // Cuts edge (a, b), the longest edge of every face holding it, in all of them.
  void split(std::uint32_t a, std::uint32_t b) {
    if (out_.mesh.positions.size() + 1 > options_.max_vertices) {
      out_.budget_limited = true;
      return;
    }
    const std::uint32_t low = std::min(a, b);
    const std::uint32_t high = std::max(a, b);
    double t = 0.5;
    if (options_.dither_amount > 0) {
      std::uniform_real_distribution<double> shift(-options_.dither_amount, options_.dither_amount);
      t += shift(random_);
    }
    const auto m = static_cast<VertexIndex>(out_.mesh.positions.size());
    out_.mesh.positions.push_back(out_.mesh.positions[low] +
                                  t * (out_.mesh.positions[high] - out_.mesh.positions[low]));
    const EdgeFaces& slot = edges_.at(edge_key(a, b));
    std::vector<std::uint32_t> holders;
    for (const std::uint32_t g : slot.face) {
      if (g != kNoFace) holders.push_back(g);
    }
    const auto& others = more(edge_key(a, b));
    holders.insert(holders.end(), others.begin(), others.end());
    for (const std::uint32_t g : holders) {
      auto face = out_.mesh.faces[g];
      // Rotate so that the cut edge is face[0]-face[1] (orientation kept).
      while (!((face[0] == low && face[1] == high) || (face[0] == high && face[1] == low))) {
        face = {face[1], face[2], face[0]};
      }
      const FaceIndex parent = out_.parent_face[g];
      remove_face(g);
      add_face({face[0], m, face[2]}, parent);
      add_face({m, face[1], face[2]}, parent);
    }
  }

  // Cuts face f through its longest edge, after cutting the neighbours in its way along the
  // longest-edge propagation path (an explicit stack: the path can be long on needles).
  void bisect(std::uint32_t f) {
    std::vector<std::uint32_t> path = {f};
    while (!path.empty() && !out_.budget_limited) {
      const std::uint32_t g = path.back();
      if (!alive_[g]) {
        path.pop_back();
        continue;
      }
      const auto [a, b] = longest_edge(g);
      const std::uint32_t next = blocking_neighbour(g, a, b);
      if (next == kNoFace) {
        split(a, b);
        path.pop_back();
      } else {
        path.push_back(next);
      }
    }
  }

  // Cotangent of the angle at `apex` of the triangle (apex, a, b).
  double cotangent(std::uint32_t apex, std::uint32_t a, std::uint32_t b) const {
    const Eigen::Vector3d u = out_.mesh.positions[a] - out_.mesh.positions[apex];
    const Eigen::Vector3d v = out_.mesh.positions[b] - out_.mesh.positions[apex];
    const double cross = u.cross(v).norm();
    return cross > 0 ? u.dot(v) / cross : std::numeric_limits<double>::infinity();
  }

  // Lawson flips towards the Delaunay triangulation of every input face's points: an edge
  // between two faces of the same input face (so the pair is planar, and its quad convex when
  // the edge is not locally Delaunay) is flipped when the angles facing it sum past pi. The
  // input's edges and the surface stay as they are.
  void flip_to_delaunay() {
    std::vector<std::uint64_t> pending;
    pending.reserve(edges_.size());
    for (const auto& [key, slot] : edges_) pending.push_back(key);
    std::sort(pending.begin(), pending.end());  // a deterministic order
    while (!pending.empty()) {
      const std::uint64_t key = pending.back();
      pending.pop_back();
      auto it = edges_.find(key);
      if (it == edges_.end() || !more(key).empty()) continue;
      const auto [f, g] = it->second.face;
      if (f == kNoFace || g == kNoFace || out_.parent_face[f] != out_.parent_face[g]) continue;
      const auto a = static_cast<std::uint32_t>(key >> 32);
      const auto b = static_cast<std::uint32_t>(key & 0xffffffffu);
      auto rotated = [&](std::uint32_t face) {  // (x, y, apex) with {x, y} = {a, b}
        auto corners = out_.mesh.faces[face];
        while (corners[2] == a || corners[2] == b) corners = {corners[1], corners[2], corners[0]};
        return corners;
      };
      const auto first = rotated(f);   // (x, y, c): edge x -> y
      const auto second = rotated(g);  // (y, x, d)
      const std::uint32_t c = first[2];
      const std::uint32_t d = second[2];
      if (c == d || second[0] != first[1]) continue;  // a fold or inconsistent winding
      if (!(cotangent(c, first[0], first[1]) + cotangent(d, first[0], first[1]) < -1e-12)) continue;
      if (edges_.contains(edge_key(c, d))) continue;  // the other diagonal exists already
      const FaceIndex parent = out_.parent_face[f];
      remove_face(f);
      remove_face(g);
      add_face({first[0], d, c}, parent);
      add_face({d, first[1], c}, parent);
      for (const std::uint64_t outer : {edge_key(first[0], d), edge_key(d, first[1]),
                                        edge_key(first[1], c), edge_key(c, first[0])}) {
        pending.push_back(outer);
      }
    }
  }

  BisectionOptions options_;
  std::mt19937_64 random_;
  SubdividedMesh out_;
  std::vector<std::uint8_t> alive_;
  std::unordered_map<std::uint64_t, EdgeFaces> edges_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> more_;
};

}  // namespace

SubdividedMesh bisect_longest_edges(const TriangleMesh& mesh, const BisectionOptions& options) {
  return Bisector(mesh, options).run();
}

}  // namespace bluedart::core::detail
