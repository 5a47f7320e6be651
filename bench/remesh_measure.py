"""An instrument independent of bluedart for judging remeshes, for bench/remesh_bench.sh.

Uses Open3D (reading, connected components, manifold tests, exact point-to-triangle distances
through RaycastingScene) and numpy; nothing of bluedart's code. Run it with the Python that has
Open3D (Debian's python3-open3d: /usr/bin/python3).

usage:
  remesh_measure.py measure MESH [--reference INPUT] [--samples K] [--seed S]
                    [--crease-degrees D] [--crease-tolerance F] [--json OUT]
      Judges MESH; with --reference, also against INPUT (the mesh it was made from). Prints one
      JSON object (or writes it to OUT):
        vertices (referenced by a face), unreferenced_vertices, faces, degenerate_faces
        (repeated index or zero area), angles: min, max, mean, below_30_percent,
        percentiles (1, 5, 50), histogram (10-degree bins, [0,10) .. [170,180]);
        topology: edge_manifold (Open3D, boundary edges allowed), vertex_manifold,
        orientable, euler (V - E + F), components (edge-connected triangle clusters),
        boundary_loops, genus (when the mesh is a manifold and orientable), non_manifold_edges;
        with --reference: the same topology of INPUT, same_topology (components, boundary
        loops and Euler characteristic equal), hausdorff (symmetric, mesh units) and
        hausdorff_over_diagonal (INPUT's bounding-box diagonal), one_sided (both directions)
        and mean distances: K points drawn uniformly by area on each surface plus every
        vertex, each point's exact distance to the other surface's triangles; crease_coverage:
        input edges whose dihedral angle exceeds D degrees (default 60), four points on each,
        the fraction of those points within F (default 0.05) times MESH's mean edge length of
        an edge of MESH; corner_coverage: input crease corners (three or more crease edges,
        or one) with a vertex of MESH that close; the same for boundary edges.
  remesh_measure.py convert INPUT OUT.off [--weld F]
      Reads INPUT with Open3D (OBJ, PLY, OFF, STL, glTF/GLB), merges vertices closer than F
      times the bounding-box diagonal (default 1e-7; glTF assets duplicate positions along UV
      seams), drops degenerate and duplicated triangles and unreferenced vertices, and writes
      OFF with 17 significant digits, so that every tool reads the same welded surface.
exit codes: 0 ok, 1 usage, 2 cannot read a mesh, 3 Open3D or numpy missing
"""
import argparse
import json
import math
import sys

try:
    import numpy as np
    import open3d as o3d
except ImportError as missing:
    print(f"remesh_measure: {missing} (install python3-open3d, use /usr/bin/python3)",
          file=sys.stderr)
    sys.exit(3)


def read_mesh(path):
    """Vertices (V,3 float64) and triangles (F,3 int64) as stored in the file."""
    mesh = o3d.io.read_triangle_mesh(path, enable_post_processing=False, print_progress=False)
    if not mesh.has_triangles():
        print(f"remesh_measure: no triangles read from {path}", file=sys.stderr)
        sys.exit(2)
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.triangles, dtype=np.int64)


def to_open3d(vertices, triangles):
    return o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(vertices),
                                     o3d.utility.Vector3iVector(triangles.astype(np.int32)))


def bbox_diagonal(vertices, triangles):
    used = vertices[np.unique(triangles)]
    return float(np.linalg.norm(used.max(axis=0) - used.min(axis=0)))


def face_areas(vertices, triangles):
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)


def undirected_edges(triangles):
    """Unique undirected edges (E,2) and how many triangles use each."""
    pairs = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    pairs.sort(axis=1)
    return np.unique(pairs, axis=0, return_counts=True)


# Angles ---------------------------------------------------------------------------------------

def angle_summary(vertices, triangles):
    a, b, c = (vertices[triangles[:, k]] for k in range(3))

    def corner(p, q, r):  # angle at p of triangle p q r, degrees
        u, v = q - p, r - p
        cosine = np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
        return np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))

    with np.errstate(invalid="ignore", divide="ignore"):
        angles = np.stack([corner(a, b, c), corner(b, c, a), corner(c, a, b)], axis=1)
    repeated = (triangles[:, 0] == triangles[:, 1]) | (triangles[:, 1] == triangles[:, 2]) | (
        triangles[:, 2] == triangles[:, 0])
    degenerate = repeated | (face_areas(vertices, triangles) <= 0) | np.isnan(angles).any(axis=1)
    good = angles[~degenerate].ravel()
    histogram, _ = np.histogram(good, bins=18, range=(0.0, 180.0))
    return int(degenerate.sum()), {
        "min": float(good.min()) if good.size else None,
        "max": float(good.max()) if good.size else None,
        "mean": float(good.mean()) if good.size else None,
        "below_30_percent": float(100.0 * (good < 30.0).mean()) if good.size else None,
        "below_30": int((good < 30.0).sum()),
        "percentiles": {str(p): float(np.percentile(good, p)) for p in (1, 5, 50)} if good.size else {},
        "histogram": [int(count) for count in histogram],
    }


# Topology -------------------------------------------------------------------------------------

def count_loops(boundary_edges):
    """Connected pieces of the boundary-edge graph (one per loop where the mesh is a manifold)."""
    parent = {}

    def find(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for u, v in boundary_edges.tolist():
        parent[find(u)] = find(v)
    return len({find(x) for x in list(parent)})


def topology(vertices, triangles):
    mesh = to_open3d(vertices, triangles)
    edges, counts = undirected_edges(triangles)
    used = np.unique(triangles)
    euler = int(used.size - len(edges) + len(triangles))
    clusters, _, _ = mesh.cluster_connected_triangles()
    components = int(np.unique(np.asarray(clusters)).size)
    loops = count_loops(edges[counts == 1])
    edge_manifold = bool(mesh.is_edge_manifold(allow_boundary_edges=True))
    vertex_manifold = bool(mesh.is_vertex_manifold())
    orientable = bool(mesh.is_orientable()) if edge_manifold else False
    genus = None
    if edge_manifold and vertex_manifold and orientable:
        twice_genus = 2 * components - loops - euler
        genus = twice_genus // 2 if twice_genus % 2 == 0 else twice_genus / 2
    return {
        "edge_manifold": edge_manifold,
        "vertex_manifold": vertex_manifold,
        "orientable": orientable,
        "non_manifold_edges": int((counts > 2).sum()),
        "boundary_edges": int((counts == 1).sum()),
        "euler": euler,
        "components": components,
        "boundary_loops": loops,
        "genus": genus,
    }


# Distances ------------------------------------------------------------------------------------

def surface_points(vertices, triangles, count, rng):
    """`count` points uniform by area on the triangles, plus every referenced vertex."""
    areas = face_areas(vertices, triangles)
    chosen = rng.choice(len(triangles), size=count, p=areas / areas.sum())
    r1, r2 = np.sqrt(rng.random(count)), rng.random(count)
    a, b, c = (vertices[triangles[chosen, k]] for k in range(3))
    points = (1 - r1)[:, None] * a + (r1 * (1 - r2))[:, None] * b + (r1 * r2)[:, None] * c
    return np.concatenate([points, vertices[np.unique(triangles)]])


def distances_to(vertices, triangles, points, origin):
    """Each point's exact distance to the nearest triangle (Open3D's BVH works in float32, so
    coordinates are taken relative to `origin`, the reference's bounding-box centre)."""
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor((vertices - origin).astype(np.float32)),
                        o3d.core.Tensor(triangles.astype(np.uint32)))
    queries = o3d.core.Tensor((points - origin).astype(np.float32))
    return scene.compute_distance(queries).numpy().astype(np.float64)


# Features -------------------------------------------------------------------------------------

def sharp_edges(vertices, triangles, degrees):
    """Edges of exactly two triangles whose normals differ by more than `degrees`."""
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    normals = np.cross(b - a, c - a)
    lengths = np.linalg.norm(normals, axis=1)
    normals = normals / np.where(lengths > 0, lengths, 1.0)[:, None]
    face_of = {}
    sharp = []
    for face, tri in enumerate(triangles.tolist()):
        for k in range(3):
            key = (min(tri[k], tri[(k + 1) % 3]), max(tri[k], tri[(k + 1) % 3]))
            face_of.setdefault(key, []).append(face)
    threshold = math.cos(math.radians(degrees))
    for key, faces in face_of.items():
        if len(faces) == 2 and float(normals[faces[0]] @ normals[faces[1]]) < threshold:
            sharp.append(key)
    return np.array(sharp, dtype=np.int64).reshape(-1, 2)


def distance_to_edges(points, vertices, edges, neighbours=24):
    """Each point's distance to the nearest of `edges` (segments), searched among the edges
    whose midpoints are the point's `neighbours` nearest."""
    p0, p1 = vertices[edges[:, 0]], vertices[edges[:, 1]]
    midpoints = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(0.5 * (p0 + p1)))
    tree = o3d.geometry.KDTreeFlann(midpoints)
    k = min(neighbours, len(edges))
    candidates = np.array([np.asarray(tree.search_knn_vector_3d(point, k)[1]) for point in points])
    a, b = p0[candidates], p1[candidates]
    direction = b - a
    t = np.einsum("ijk,ijk->ij", points[:, None, :] - a, direction) / np.maximum(
        np.einsum("ijk,ijk->ij", direction, direction), 1e-300)
    closest = a + np.clip(t, 0.0, 1.0)[:, :, None] * direction
    return np.linalg.norm(points[:, None, :] - closest, axis=2).min(axis=1)


def coverage(in_vertices, feature_edges, out_vertices, out_edges, tolerance, rng, limit=40000):
    """Fraction of points on `feature_edges` within `tolerance` of an output edge, and of the
    features' corners (vertices with one or three or more feature edges) within `tolerance`
    of an output vertex."""
    if len(feature_edges) == 0:
        return None
    fractions = np.array([0.125, 0.375, 0.625, 0.875])
    a, b = in_vertices[feature_edges[:, 0]], in_vertices[feature_edges[:, 1]]
    points = (a[:, None, :] + fractions[None, :, None] * (b - a)[:, None, :]).reshape(-1, 3)
    if len(points) > limit:
        points = points[rng.choice(len(points), size=limit, replace=False)]
    edge_hits = distance_to_edges(points, out_vertices, out_edges) <= tolerance
    ends, degree = np.unique(feature_edges.ravel(), return_counts=True)
    corners = ends[(degree == 1) | (degree >= 3)]
    corner_fraction = None
    if corners.size:
        corner_points = in_vertices[corners]
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(out_vertices))
        tree = o3d.geometry.KDTreeFlann(cloud)
        nearest = np.array([math.sqrt(tree.search_knn_vector_3d(p, 1)[2][0]) for p in corner_points])
        corner_fraction = float((nearest <= tolerance).mean())
    return {
        "edges": int(len(feature_edges)),
        "fraction": float(edge_hits.mean()),
        "corners": int(corners.size),
        "corner_fraction": corner_fraction,
    }


# Commands -------------------------------------------------------------------------------------

def measure(args):
    vertices, triangles = read_mesh(args.mesh)
    degenerate, angles = angle_summary(vertices, triangles)
    used = np.unique(triangles)
    result = {
        "mesh": args.mesh,
        "vertices": int(used.size),
        "unreferenced_vertices": int(len(vertices) - used.size),
        "faces": int(len(triangles)),
        "degenerate_faces": degenerate,
        "angles": angles,
        "topology": topology(vertices, triangles),
    }
    if args.reference:
        rng = np.random.default_rng(args.seed)
        in_vertices, in_triangles = read_mesh(args.reference)
        diagonal = bbox_diagonal(in_vertices, in_triangles)
        used_input = in_vertices[np.unique(in_triangles)]
        origin = 0.5 * (used_input.min(axis=0) + used_input.max(axis=0))
        result["reference"] = args.reference
        result["reference_topology"] = topology(in_vertices, in_triangles)
        keys = ("components", "boundary_loops", "euler")
        result["same_topology"] = all(
            result["topology"][key] == result["reference_topology"][key] for key in keys)
        to_input = distances_to(in_vertices, in_triangles,
                                surface_points(vertices, triangles, args.samples, rng), origin)
        to_output = distances_to(vertices, triangles,
                                 surface_points(in_vertices, in_triangles, args.samples, rng), origin)
        hausdorff = max(to_input.max(), to_output.max())
        result["diagonal"] = diagonal
        result["hausdorff"] = float(hausdorff)
        result["hausdorff_over_diagonal"] = float(hausdorff / diagonal)
        result["one_sided_over_diagonal"] = {"output_to_input": float(to_input.max() / diagonal),
                                             "input_to_output": float(to_output.max() / diagonal)}
        result["mean_distance_over_diagonal"] = float(
            0.5 * (to_input.mean() + to_output.mean()) / diagonal)
        out_edges, _ = undirected_edges(triangles)
        mean_edge = float(np.linalg.norm(vertices[out_edges[:, 0]] - vertices[out_edges[:, 1]],
                                         axis=1).mean())
        tolerance = args.crease_tolerance * mean_edge
        in_edges, in_counts = undirected_edges(in_triangles)
        result["feature_tolerance"] = tolerance
        result["crease_coverage"] = coverage(
            in_vertices, sharp_edges(in_vertices, in_triangles, args.crease_degrees),
            vertices, out_edges, tolerance, rng)
        result["boundary_coverage"] = coverage(in_vertices, in_edges[in_counts == 1], vertices,
                                               out_edges, tolerance, rng)
    text = json.dumps(result, indent=1)
    if args.json:
        with open(args.json, "w") as out:
            out.write(text + "\n")
    else:
        print(text)
    return 0


def convert(args):
    vertices, triangles = read_mesh(args.input)
    mesh = to_open3d(vertices, triangles)
    mesh.merge_close_vertices(args.weld * bbox_diagonal(vertices, triangles))
    mesh.remove_degenerate_triangles()
    mesh.remove_duplicated_triangles()
    mesh.remove_unreferenced_vertices()
    out_vertices, out_triangles = np.asarray(mesh.vertices), np.asarray(mesh.triangles)
    with open(args.output, "w") as out:
        out.write(f"OFF\n{len(out_vertices)} {len(out_triangles)} 0\n")
        for x, y, z in out_vertices.tolist():
            out.write(f"{x!r} {y!r} {z!r}\n")
        for a, b, c in out_triangles.tolist():
            out.write(f"3 {a} {b} {c}\n")
    print(json.dumps({"input": args.input, "output": args.output, "vertices": len(out_vertices),
                      "faces": len(out_triangles)}))
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    judge = commands.add_parser("measure")
    judge.add_argument("mesh")
    judge.add_argument("--reference")
    judge.add_argument("--samples", type=int, default=200000)
    judge.add_argument("--seed", type=int, default=1)
    judge.add_argument("--crease-degrees", type=float, default=60.0)
    judge.add_argument("--crease-tolerance", type=float, default=0.05)
    judge.add_argument("--json")
    change = commands.add_parser("convert")
    change.add_argument("input")
    change.add_argument("output")
    change.add_argument("--weld", type=float, default=1e-7)
    args = parser.parse_args()
    return measure(args) if args.command == "measure" else convert(args)


if __name__ == "__main__":
    sys.exit(main())
