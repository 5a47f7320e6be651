#!/usr/bin/env bash
# Peers judged like bluedart, and timed against it. Not part of `make test` or CI; each peer is
# skipped, with a line saying so, when it is not installed (apt-get install python3-open3d;
# apt-get install meshlab xvfb).
#
# 1. Spacing: Open3D's TriangleMesh.sample_points_poisson_disk and MeshLab's "Poisson-disk
#    Sampling" (exact sample count) on the meshes bluedart_spacing_bench writes, each output
#    judged by `bluedart_spacing_bench --judge` (the reference metric, bluedart analyze's LFE).
#    The peers' points carry no classes or radii: corners count any sample on them, crease
#    coverage and pair figures are not given.
# 2. Speed: `bluedart sample MESH -n COUNT -o out.ply` (default mode, whole command) against
#    `meshlabserver -i MESH -o out.xyz -s poisson.mlx` (whole command, exact count), on fandisk
#    midpoint-subdivided twice (231,264 faces, the same OFF file for both) at 10,000 samples,
#    median of 3 rounds (the tools alternate in each), and the ratio; the paper's sampler and
#    MeshLab's load-and-save alone are timed too.
#
# usage: bench/peer_spacing.sh [BUILD_DIR]
#   env: SHAPES (bench names, comma-separated), SAMPLES (default 2000), SPEED_MESH (fandisk.off),
#        SPEED_LEVELS (2), SPEED_COUNT (10000), RUNS (3), SKIP_SPACING=1, SKIP_SPEED=1
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
bench=$build/bench/bluedart_spacing_bench
cli=$build/client/bluedart
for tool in "$bench" "$cli"; do
  [[ -x $tool ]] || { echo "missing $tool: build bluedart_spacing_bench and bluedart first" >&2; exit 1; }
done
shapes=${SHAPES:-builtin:cad_cylinder,builtin:box12,builtin:bracket,builtin:strip_plane,builtin:random_delaunay,builtin:torus,builtin:holed_box,fandisk.off,bunny.off,block.off,casting.off,sharp_sphere.off,hand.off,mask.off,fertility.off}
samples=${SAMPLES:-2000}
runs=${RUNS:-3}
work=$(mktemp -d)
xvfb_pid=""
cleanup() {
  if [[ -n $xvfb_pid ]]; then kill "$xvfb_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

now_ms() { echo $(( $(date +%s%N) / 1000000 )); }
median() { sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

# Python with Open3D (Debian's package installs it for /usr/bin/python3).
python=""
for candidate in python3 /usr/bin/python3; do
  if command -v "$candidate" >/dev/null && "$candidate" -c "import open3d" 2>/dev/null; then
    python=$candidate
    break
  fi
done

# MeshLab: meshlabserver needs an X display; one Xvfb for the whole script.
meshlab=""
if command -v meshlabserver >/dev/null && command -v Xvfb >/dev/null; then
  display=:$((90 + RANDOM % 9))
  Xvfb "$display" -screen 0 640x480x24 >/dev/null 2>&1 &
  xvfb_pid=$!
  sleep 1
  meshlab=meshlabserver
fi

poisson_script() {  # $1 = sample count; MeshLab 2020.09's parameters, exact count on
  cat <<EOF
<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="Poisson-disk Sampling">
  <Param type="RichInt" value="$1" name="SampleNum"/>
  <Param type="RichAbsPerc" value="0" min="0" max="100" name="Radius"/>
  <Param type="RichInt" value="20" name="MontecarloRate"/>
  <Param type="RichBool" value="false" name="SaveMontecarlo"/>
  <Param type="RichBool" value="false" name="ApproximateGeodesicDistance"/>
  <Param type="RichBool" value="false" name="Subsample"/>
  <Param type="RichBool" value="false" name="RefineFlag"/>
  <Param type="RichMesh" value="0" name="RefineMesh"/>
  <Param type="RichBool" value="true" name="BestSampleFlag"/>
  <Param type="RichInt" value="10" name="BestSamplePool"/>
  <Param type="RichBool" value="true" name="ExactNumFlag"/>
  <Param type="RichFloat" value="1" name="RadiusVariance"/>
 </filter>
</FilterScript>
EOF
}

# MeshLab 2020.09's OBJ reader asserts on plain v/f files: it gets the same mesh as OFF.
obj_to_off() {  # in.obj out.off
  awk 'FNR == NR { if ($1 == "v") nv++; else if ($1 == "f") nf++; next }
       FNR == 1 { print "OFF"; print nv, nf, 0 }
       $1 == "v" { print $2, $3, $4 }
       $1 == "f" { print 3, $2 - 1, $3 - 1, $4 - 1 }' "$1" "$1" >"$2"
}

run_meshlab() {  # mesh.off out.xyz [script]
  if [[ $# -ge 3 ]]; then
    DISPLAY=$display "$meshlab" -i "$1" -o "$2" -s "$3" >"$work/meshlab.log" 2>&1
  else
    DISPLAY=$display "$meshlab" -i "$1" -o "$2" >"$work/meshlab.log" 2>&1
  fi
}

if [[ -z ${SKIP_SPACING:-} ]]; then
  "$bench" --write-meshes "$work/meshes" --shapes "$shapes" >"$work/meshes.txt"
  echo "Peers' spacing, N = $samples (bluedart's own rows: bluedart_spacing_bench --samples $samples)"
  echo
  header=1
  judge() {  # mesh points label ms
    local out
    out=$("$bench" --judge "$1" "$2" --label "$3" --time-ms "$4" --samples "$samples" 2>>"$work/judge.log")
    if [[ $header == 1 ]]; then echo "$out"; header=0; else echo "$out" | tail -n +3; fi
  }
  [[ -n $python ]] || echo "Open3D: not installed (apt-get install python3-open3d), skipped"
  [[ -n $meshlab ]] || echo "MeshLab: meshlabserver or Xvfb not installed (apt-get install meshlab xvfb), skipped"
  while read -r mesh; do
    name=$(basename "$mesh" .obj)
    echo "$name" >&2
    if [[ -n $python ]]; then
      if ms=$("$python" "$here/open3d_poisson.py" "$mesh" "$samples" "$work/$name.open3d.xyz"); then
        judge "$mesh" "$work/$name.open3d.xyz" open3d "$ms"
      else
        echo "| $name | open3d | failed |"
      fi
    fi
    if [[ -n $meshlab ]]; then
      poisson_script "$samples" >"$work/poisson.mlx"
      obj_to_off "$mesh" "$work/$name.off"
      start=$(now_ms)
      if run_meshlab "$work/$name.off" "$work/$name.meshlab.xyz" "$work/poisson.mlx"; then
        judge "$mesh" "$work/$name.meshlab.xyz" meshlab "$(( $(now_ms) - start ))"
      else
        echo "| $name | meshlab | failed: $(tail -1 "$work/meshlab.log") |"
      fi
    fi
  done <"$work/meshes.txt"
  echo
fi

if [[ -z ${SKIP_SPEED:-} ]]; then
  speed_mesh=${SPEED_MESH:-fandisk.off}
  levels=${SPEED_LEVELS:-2}
  count=${SPEED_COUNT:-10000}
  large_obj=$("$bench" --write-meshes "$work/large" --levels "$levels" --shapes "$speed_mesh")
  faces=$(grep -c '^f ' "$large_obj")
  large=${large_obj%.obj}.off  # both tools read the same OFF file
  obj_to_off "$large_obj" "$large"
  echo "Speed: $(basename "$large") ($faces faces, $speed_mesh subdivided $levels times), $count samples, median of $runs runs, whole commands"
  echo
  # The tools alternate within each round, so that a change of load hits them alike.
  poisson_script "$count" >"$work/poisson.mlx"
  : >"$work/ours.ms"; : >"$work/paper.ms"; : >"$work/theirs.ms"; : >"$work/io.ms"
  for _ in $(seq "$runs"); do
    start=$(now_ms); "$cli" sample "$large" -n "$count" -o "$work/ours.ply" >"$work/ours.log" 2>&1
    echo $(( $(now_ms) - start )) >>"$work/ours.ms"
    start=$(now_ms)
    "$cli" sample "$large" -n "$count" --domain levels --plain-edges --no-chord-test -o "$work/paper.ply" >/dev/null 2>&1
    echo $(( $(now_ms) - start )) >>"$work/paper.ms"
    if [[ -n $meshlab ]]; then
      start=$(now_ms); run_meshlab "$large" "$work/theirs.xyz" "$work/poisson.mlx"
      echo $(( $(now_ms) - start )) >>"$work/theirs.ms"
      start=$(now_ms); run_meshlab "$large" "$work/copy.ply"
      echo $(( $(now_ms) - start )) >>"$work/io.ms"
    fi
  done
  ours=$(median <"$work/ours.ms")
  paper=$(median <"$work/paper.ms")
  ours_count=$(sed -n 's/^bluedart: \([0-9]*\) samples.*/\1/p' "$work/ours.log")
  echo "| tool | command | output | ms (median; all runs) | MeshLab / bluedart |"
  echo "|---|---|---|---|---|"
  echo "| bluedart | \`bluedart sample MESH -n $count -o out.ply\` | $ours_count | $ours ($(paste -sd, "$work/ours.ms")) | 1 |"
  echo "| bluedart, the paper's sampler | \`... --domain levels --plain-edges --no-chord-test\` | | $paper ($(paste -sd, "$work/paper.ms")) | |"
  if [[ -n $meshlab ]]; then
    theirs=$(median <"$work/theirs.ms")
    io=$(median <"$work/io.ms")
    theirs_count=$(wc -l <"$work/theirs.xyz")
    ratio=$(awk -v a="$theirs" -v b="$ours" 'BEGIN { printf "%.1f", a / b }')
    paper_ratio=$(awk -v a="$theirs" -v b="$paper" 'BEGIN { printf "%.1f", a / b }')
    echo "| MeshLab 2020.09 | \`meshlabserver -i MESH -o out.xyz -s poisson.mlx\` (Poisson-disk, exact count) | $theirs_count | $theirs ($(paste -sd, "$work/theirs.ms")) | **$ratio** ($paper_ratio over the paper's sampler) |"
    echo "| MeshLab 2020.09 | \`meshlabserver -i MESH -o copy.ply\` (load and save only) | | $io ($(paste -sd, "$work/io.ms")) | |"
  else
    echo "MeshLab: not installed, speed comparison skipped"
  fi
fi
