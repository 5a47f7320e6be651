"""The table of bench/remesh_bench.sh: one row per mesh, vertex count and tool, from the JSON
files the script leaves in its json/ directory (NAME_COUNT_TOOL.run.json: status and whole-
command wall time; .tool.json: the tool's own report; .measure.json: remesh_measure.py).

usage: remesh_table.py JSON_DIR
Prints a Markdown table and, below it, the ratios ours / CGAL per case and their geometric
means. Time is each tool's own remeshing time (see remesh_bench.sh; MeshLab has no internal
timer, its time is the whole command); "whole" is the command.
"""
import glob
import json
import math
import os
import sys

TOOLS = ("ours", "baseline", "cgal", "cgal_n", "meshlab")
LABELS = {"ours": "bluedart", "baseline": "bluedart (baseline)", "cgal": "CGAL",
          "cgal_n": "CGAL at N", "meshlab": "MeshLab"}


def load(path):
    try:
        with open(path) as source:
            return json.load(source)
    except (OSError, ValueError):
        return None


def find_key(tree, key):
    """The first value stored under `key` anywhere in a JSON tree, or None."""
    if isinstance(tree, dict):
        if key in tree and not isinstance(tree[key], (dict, list)):
            return tree[key]
        for value in tree.values():
            found = find_key(value, key)
            if found is not None:
                return found
    elif isinstance(tree, list):
        for value in tree:
            found = find_key(value, key)
            if found is not None:
                return found
    return None


def own_time_ms(tool, report, run):
    """The tool's remeshing time: CGAL's remesh call (+ feature detection), our report's
    total minus its own Hausdorff measurement, else the whole command."""
    if report is not None:
        if tool.startswith("cgal") and "remesh_ms" in report:
            return report["remesh_ms"] + report.get("detect_ms", 0.0)
        if tool in ("ours", "baseline"):
            timings = report.get("timings_ms")  # the CLI's report: {"total", "measure", ...}
            if isinstance(timings, dict) and "total" in timings:
                return timings["total"] - timings.get("measure", 0.0)
            total = find_key(report, "total_ms")  # RemeshReport's own field names
            if total is not None:
                return total - (find_key(report, "measure_ms") or 0.0)
    return run["wall_ms"] if run else None


def cell(value, digits=1, suffix=""):
    return "-" if value is None else f"{value:.{digits}f}{suffix}"


def topology_cell(measure):
    ours, theirs = measure["topology"], measure["reference_topology"]
    if measure["same_topology"]:
        return "yes"
    changes = [f"{label} {theirs[key]}->{ours[key]}"
               for key, label in (("components", "c"), ("boundary_loops", "b"), ("euler", "chi"))
               if theirs[key] != ours[key]]
    return "no: " + ", ".join(changes)


def manifold_cell(measure):
    topology = measure["topology"]
    if topology["edge_manifold"] and topology["vertex_manifold"] and topology["orientable"]:
        return "yes"
    reasons = []
    if topology["non_manifold_edges"]:
        reasons.append(f"{topology['non_manifold_edges']} nm edges")
    if not topology["vertex_manifold"]:
        reasons.append("nm vertices")
    if topology["edge_manifold"] and not topology["orientable"]:
        reasons.append("not orientable")
    return "no" + (": " + ", ".join(reasons) if reasons else "")


def main():
    directory = sys.argv[1]
    cases = {}
    suite_order = {}
    for path in glob.glob(os.path.join(directory, "*.run.json")):
        run = load(path)
        if run:
            cases.setdefault((run["mesh"], run["count"]), {})[run["tool"]] = path[: -len(".run.json")]
            suite_order[run["mesh"]] = run.get("order", 0)
    order = sorted(cases, key=lambda case: (suite_order[case[0]], case[0], case[1]))
    print("| mesh | N | tool | vertices | off N | min angle | angles < 30 | Hausdorff / diag "
          "| crease coverage | manifold | topology kept | time ms | whole ms |")
    print("| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- | ---: | ---: |")
    ratios = []
    for mesh, count in order:
        figures = {}
        for tool in TOOLS:
            stem = cases[(mesh, count)].get(tool)
            if stem is None:
                continue
            run, report, measure = (load(stem + suffix) for suffix in
                                    (".run.json", ".tool.json", ".measure.json"))
            if run["status"] != 0 or measure is None:
                print(f"| {mesh} | {count} | {LABELS[tool]} | failed (status {run['status']}) "
                      "| | | | | | | | | |")
                continue
            time_ms = own_time_ms(tool, report, run)
            crease = measure.get("crease_coverage")
            figures[tool] = (time_ms, measure["hausdorff_over_diagonal"])
            off = 100.0 * (measure["vertices"] - count) / count
            print(f"| {mesh} | {count} | {LABELS[tool]} | {measure['vertices']} | {off:+.1f}% "
                  f"| {cell(measure['angles']['min'])} "
                  f"| {cell(measure['angles']['below_30_percent'], 2, '%')} "
                  f"| {cell(100 * measure['hausdorff_over_diagonal'], 3, '%')} "
                  f"| {cell(100 * crease['fraction'] if crease else None, 1, '%')} "
                  f"| {manifold_cell(measure)} | {topology_cell(measure)} "
                  f"| {cell(time_ms, 0)} | {run['wall_ms']} |")
        if "ours" in figures and "cgal" in figures:
            (our_ms, our_h), (cgal_ms, cgal_h) = figures["ours"], figures["cgal"]
            matched_h = figures["cgal_n"][1] if "cgal_n" in figures else None
            base_ms = figures["baseline"][0] if "baseline" in figures else None
            ratios.append((mesh, count, our_ms / cgal_ms, our_h / cgal_h,
                           our_h / matched_h if matched_h else None,
                           base_ms / cgal_ms if base_ms else None,
                           our_ms / base_ms if base_ms else None))
    if ratios:
        print()
        with_baseline = any(ratio[6] for ratio in ratios)
        extra_head = " time baseline / CGAL | time ours / baseline |" if with_baseline else ""
        extra_rule = " ---: | ---: |" if with_baseline else ""
        print("| mesh | N | time ours / CGAL | Hausdorff ours / CGAL | Hausdorff ours / CGAL at N |"
              + extra_head)
        print("| --- | ---: | ---: | ---: | ---: |" + extra_rule)
        for mesh, count, time_ratio, hausdorff_ratio, matched_ratio, base_ratio, speedup in ratios:
            extra = f" {cell(base_ratio, 2)} | {cell(speedup, 2)} |" if with_baseline else ""
            print(f"| {mesh} | {count} | {time_ratio:.2f} | {hausdorff_ratio:.2f} "
                  f"| {cell(matched_ratio, 2)} |" + extra)

        def geometric_mean(values):
            values = [value for value in values if value]
            return math.exp(sum(math.log(v) for v in values) / len(values)) if values else None

        for count in sorted({ratio[1] for ratio in ratios}):
            chosen = [ratio for ratio in ratios if ratio[1] == count]
            means = [geometric_mean(ratio[k] for ratio in chosen) for k in (2, 3, 4, 5, 6)]
            extra = f" {cell(means[3], 2)} | {cell(means[4], 2)} |" if with_baseline else ""
            print(f"| geometric mean | {count} | {cell(means[0], 2)} | {cell(means[1], 2)} "
                  f"| {cell(means[2], 2)} |" + extra)
    return 0


if __name__ == "__main__":
    sys.exit(main())
