"""Open3D's Poisson-disk sampling of one mesh, for bench/peer_spacing.sh.

usage: open3d_poisson.py MESH N OUT.xyz
Samples N points with TriangleMesh.sample_points_poisson_disk (its defaults: init_factor 5,
uniform initial sampling, then Yuksel's weighted sample elimination), writes them as XYZ and
prints the wall time of the sampling call in milliseconds. Exits 3 when Open3D is missing.
"""
import sys
import time

try:
    import open3d as o3d
except ImportError:
    sys.exit(3)


def main():
    mesh_path, count, out_path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    mesh = o3d.io.read_triangle_mesh(mesh_path)
    if not mesh.has_triangles():
        print(f"{mesh_path}: no triangles read", file=sys.stderr)
        return 2
    start = time.perf_counter()
    cloud = mesh.sample_points_poisson_disk(number_of_points=count)
    elapsed = (time.perf_counter() - start) * 1000.0
    with open(out_path, "w") as out:
        for x, y, z in cloud.points:
            out.write(f"{x!r} {y!r} {z!r}\n")
    print(f"{elapsed:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
