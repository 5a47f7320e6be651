#!/usr/bin/env bash
# The sampler's --unfolded-edges against the plain edge graph: quality of 2000 uniform samples
# (as rated by `bluedart analyze`) and the cost of sampling (wall time and peak memory of the
# whole command, from /usr/bin/time), both modes in the same run. Machines here are shared:
# read the ratios.
#
# usage: bench/unfolded_edges.sh [BUILD_DIR]   (default: build)
set -euo pipefail
build=${1:-build}
[[ -x /usr/bin/time ]] || { echo "unfolded_edges.sh: needs /usr/bin/time (apt-get install time)" >&2; exit 1; }
command -v python3 >/dev/null || { echo "unfolded_edges.sh: needs python3" >&2; exit 1; }
bluedart="$build/client/bluedart"
shared="$(cd "$(dirname "$0")/.." && pwd)/../shared/data/meshes"
meshes=(builtin:torus)
for name in block.off bunny.off; do
  [[ -f "$shared/$name" ]] && meshes+=("$shared/$name")
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%-14s %-9s %8s %8s %7s %7s %8s\n' mesh graph seconds peak_MB rho lfe coverage
for mesh in "${meshes[@]}"; do
  for mode in plain unfolded; do
    flags=(--uniform -n 2000 --seed 1)
    [[ $mode == unfolded ]] && flags+=(--unfolded-edges)
    /usr/bin/time -f '%e %M' -o "$out/time" "$bluedart" sample "$mesh" "${flags[@]}" \
      -o "$out/points.ply" 2>/dev/null
    read -r seconds kilobytes < "$out/time"
    "$bluedart" analyze "$mesh" "$out/points.ply" --json "$out/spectrum.json" 2>/dev/null
    python3 - "$out/spectrum.json" "$(basename "$mesh")" "$mode" "$seconds" "$kilobytes" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["average"]
print(f"{sys.argv[2]:<14} {sys.argv[3]:<9} {float(sys.argv[4]):8.2f} {int(sys.argv[5]) / 1024:8.1f}"
      f" {s['rho']:7.3f} {s['low_frequency_energy']:7.3f} {s['coverage_ratio']:8.2f}")
PY
  done
done
