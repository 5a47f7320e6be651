#!/usr/bin/env bash
# `bluedart remesh` against CGAL's isotropic_remeshing (and MeshLab's isotropic explicit
# remeshing when meshlabserver is installed), side by side on the same input files, every
# output judged by bench/remesh_measure.py (Open3D + numpy, none of bluedart's code).
# Not part of `make test` or CI. Skips, with a line saying why, when CGAL's headers
# (apt-get install libcgal-dev) or Open3D for /usr/bin/python3 (apt-get install
# python3-open3d) are missing; without a `bluedart remesh` it measures CGAL alone.
#
# Suite (MESHES): the paper's models (fandisk, block: CAD with creases, block of genus 3;
# bunny, camelhead: open at the neck; armadillo), Khronos glTF assets (Duck, Avocado), each at
# 2,000 and 20,000 vertices (COUNTS). Every input that is not OFF is first converted to a
# welded OFF (remesh_measure.py convert) and all tools read that same file.
#
# Tools, each run as a whole command and timed by the wall clock, one after the other:
#   ours:  bluedart remesh IN -n N -o OUT.off --seed S --threads T --report R.json
#          [--no-hausdorff, when the CLI has it] $OURS_FLAGS
#   cgal:  cgal_remesh IN N OUT.off  (bench/cgal_remesh.cpp, compiled once with g++ -O2 into
#          BUILD_DIR/bench-cgal/, again only when the source is newer): 5 iterations, edges
#          sharper than 60 degrees constrained (split and collapsed along their polylines,
#          protect_constraints false), edge length L = sqrt(2 A / (sqrt(3) N)) from the area A
#   cgal_n: cgal_remesh again, asked for N * N / V where V is the first run's vertex count, so
#          that it lands near N: the Hausdorff ratio compares at (about) the same vertex count
# The table's time column is each tool's own remeshing time: for cgal the isotropic_remeshing
# call (plus detect_sharp_edges), for ours the report's total_ms minus measure_ms (its own
# Hausdorff measurement) when the report has them, else the whole command (MeshLab: 5
# iterations of its isotropic explicit remeshing at CGAL's L, creases over 60 degrees, timed
# as a whole command); the whole-command
# times are in the JSON files. Ratios: ours / cgal.
#
# usage: bench/remesh_bench.sh [BUILD_DIR]       (default: ./build)
# The table: bench/remesh_table.py over the JSON files.
#   env: BLUEDART (the CLI; default BUILD_DIR/client/bluedart), MESHES (comma-separated, names
#        in ../shared/data/meshes or paths), COUNTS (2000,20000), SEED (1), THREADS (1, so both
#        tools run on one core), OURS_FLAGS (--uniform: one radius, as isotropic remeshing),
#        SAMPLES (points per surface for the Hausdorff distance, 200000), TIMEOUT (seconds per
#        tool run, 300), OUT_DIR (keep inputs, outputs, JSON and table.md there; default a
#        temporary directory removed at exit), CXX (g++), BASELINE (a second bluedart CLI,
#        e.g. a copy of the starting build, run with the same flags right after ours in every
#        case as the tool "baseline": the table then gives time ours / baseline from the same
#        run; its output is measured only when it differs from ours), MESHLAB (0: skip it)
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
build=${1:-$root/build}
mkdir -p "$build"
build=$(cd "$build" && pwd)
data=${BLUEDART_SHARED_DATA_DIR:-$root/../shared/data}
cli=${BLUEDART:-$build/client/bluedart}
meshes=${MESHES:-fandisk,block,bunny,camelhead,armadillo,gltf/Duck/glTF-Binary/Duck.glb,gltf/Avocado/glTF/Avocado.gltf}
counts=${COUNTS:-2000,20000}
seed=${SEED:-1}
threads=${THREADS:-1}
ours_flags=${OURS_FLAGS:---uniform}
samples=${SAMPLES:-200000}
timeout_s=${TIMEOUT:-300}
cxx=${CXX:-g++}

# Peers present? Each missing one is a clean skip, not a failure.
python=""
for candidate in /usr/bin/python3 python3; do
  if command -v "$candidate" >/dev/null && "$candidate" -c "import open3d, numpy" 2>/dev/null; then
    python=$candidate
    break
  fi
done
if [[ -z $python ]]; then
  echo "remesh_bench: skipped: no Python with Open3D and numpy (apt-get install python3-open3d)" >&2
  exit 0
fi
cgal_header=/usr/include/CGAL/Polygon_mesh_processing/remesh.h
if [[ ! -f $cgal_header ]] || ! command -v "$cxx" >/dev/null; then
  echo "remesh_bench: skipped: CGAL's headers or $cxx missing (apt-get install libcgal-dev)" >&2
  exit 0
fi

# The CGAL program: compiled once, cached under the build directory (about a minute).
cgal=$build/bench-cgal/cgal_remesh
if [[ ! -x $cgal || $here/cgal_remesh.cpp -nt $cgal ]]; then
  mkdir -p "$build/bench-cgal"
  echo "remesh_bench: compiling $cgal (g++ -O2, once)" >&2
  nice "$cxx" -std=c++17 -O2 -DNDEBUG "$here/cgal_remesh.cpp" -o "$cgal.tmp" -lgmp -lmpfr
  mv "$cgal.tmp" "$cgal"
fi

has_ours=1
measure_flag=()
if [[ ! -x $cli ]] || ! "$cli" remesh --help >/dev/null 2>&1; then
  echo "remesh_bench: no 'bluedart remesh' at $cli (set BLUEDART=...): measuring CGAL alone" >&2
  has_ours=0
elif [[ $("$cli" remesh --help 2>&1) == *--no-hausdorff* ]]; then  # no pipe: grep -q + pipefail
  measure_flag=(--no-hausdorff)  # remesh_measure.py measures; the CLI need not measure too
fi

# MeshLab (optional): meshlabserver 2020.x needs an X display, one Xvfb for the whole run.
meshlab=""
xvfb_pid=""
baseline=${BASELINE:-}
if [[ -n $baseline && ! -x $baseline ]]; then
  echo "remesh_bench: BASELINE=$baseline is not an executable" >&2
  exit 2
fi
if [[ ${MESHLAB:-1} == 0 ]]; then
  echo "remesh_bench: MeshLab skipped (MESHLAB=0)" >&2
elif command -v meshlabserver >/dev/null && command -v Xvfb >/dev/null; then
  display=:$((90 + RANDOM % 9))
  Xvfb "$display" -screen 0 640x480x24 >/dev/null 2>&1 &
  xvfb_pid=$!
  sleep 1
  meshlab=meshlabserver
else
  echo "remesh_bench: MeshLab skipped (no meshlabserver and Xvfb)" >&2
fi

if [[ -n ${OUT_DIR:-} ]]; then
  work=$OUT_DIR
  mkdir -p "$work"
else
  work=$(mktemp -d)
fi
cleanup() {
  if [[ -n $xvfb_pid ]]; then kill "$xvfb_pid" 2>/dev/null || true; fi
  if [[ -z ${OUT_DIR:-} ]]; then rm -rf "$work"; fi
}
trap cleanup EXIT
mkdir -p "$work/inputs" "$work/outputs" "$work/json"

now_ms() { echo $(($(date +%s%N) / 1000000)); }
json_field() { "$python" -c "import json, sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }

# Writes MeshLab 2020.09's isotropic explicit remeshing script for edge length $1 and the
# bounding-box diagonal $2 (RichAbsPerc's range): 5 iterations, creases over 60 degrees.
meshlab_script() {
  cat <<EOF
<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="Remeshing: Isotropic Explicit Remeshing">
  <Param type="RichInt" value="5" name="Iterations"/>
  <Param type="RichBool" value="false" name="Adaptive"/>
  <Param type="RichBool" value="false" name="SelectedOnly"/>
  <Param type="RichAbsPerc" value="$1" min="0" max="$2" name="TargetLen"/>
  <Param type="RichFloat" value="60" name="FeatureDeg"/>
  <Param type="RichBool" value="true" name="CheckSurfDist"/>
  <Param type="RichAbsPerc" value="$(awk -v d="$2" 'BEGIN { print d / 100 }')" min="0" max="$2" name="MaxSurfDist"/>
  <Param type="RichBool" value="true" name="SplitFlag"/>
  <Param type="RichBool" value="true" name="CollapseFlag"/>
  <Param type="RichBool" value="true" name="SwapFlag"/>
  <Param type="RichBool" value="true" name="SmoothFlag"/>
  <Param type="RichBool" value="true" name="ReprojectFlag"/>
 </filter>
</FilterScript>
EOF
}

# Runs one tool on one case; records status, whole-command time and the tool's own JSON.
run_tool() {  # tool name input count
  local tool=$1 name=$2 input=$3 count=$4
  local out=$work/outputs/${name}_${count}_$tool.off
  local json=$work/json/${name}_${count}_$tool
  local start status=0
  start=$(now_ms)
  case $tool in
    ours | baseline)
      local binary=$cli
      [[ $tool == baseline ]] && binary=$baseline
      # shellcheck disable=SC2086  # OURS_FLAGS is a list of flags
      timeout "$timeout_s" "$binary" remesh "$input" -n "$count" -o "$out" --seed "$seed" \
        --threads "$threads" --report "$json.tool.json" "${measure_flag[@]}" $ours_flags \
        >"$json.stdout" 2>"$json.stderr" || status=$?
      ;;
    cgal)
      timeout "$timeout_s" "$cgal" "$input" "$count" "$out" >"$json.tool.json" \
        2>"$json.stderr" || status=$?
      ;;
    cgal_n)
      # The count CGAL's edge length gives is about proportional to the N it is derived
      # from: ask for N * N / V_first, so that the output has about N vertices and the
      # Hausdorff distances compare at the same vertex count.
      local first asked
      first=$(json_field "$work/json/${name}_${count}_cgal.tool.json" vertices)
      asked=$(((count * count + first / 2) / first))
      timeout "$timeout_s" "$cgal" "$input" "$asked" "$out" >"$json.tool.json" \
        2>"$json.stderr" || status=$?
      ;;
    meshlab)
      local script=$work/json/${name}_${count}.mlx length diagonal
      length=$(json_field "$work/json/${name}_${count}_cgal.tool.json" target_edge_length)
      diagonal=$(json_field "$work/json/${name}_${count}_cgal.measure.json" diagonal)
      meshlab_script "$length" "$diagonal" >"$script"
      DISPLAY=$display timeout "$timeout_s" meshlabserver -i "$input" -o "$out" -s "$script" \
        >"$json.stdout" 2>"$json.stderr" || status=$?
      ;;
  esac
  local wall=$(($(now_ms) - start))
  echo "{\"tool\": \"$tool\", \"mesh\": \"$name\", \"order\": $mesh_index, \"count\": $count, \"status\": $status, \"wall_ms\": $wall}" \
    >"$json.run.json"
  local ours_out=$work/outputs/${name}_${count}_ours.off
  if [[ $tool == baseline && $status == 0 && -s $out ]] && cmp -s "$out" "$ours_out" &&
    [[ -s $work/json/${name}_${count}_ours.measure.json ]]; then
    cp "$work/json/${name}_${count}_ours.measure.json" "$json.measure.json"  # same bytes
  elif ((status == 0)) && [[ -s $out ]]; then
    nice "$python" "$here/remesh_measure.py" measure "$out" --reference "$input" \
      --samples "$samples" --seed "$seed" --json "$json.measure.json" 2>>"$json.stderr" ||
      echo "remesh_bench: measuring $out failed (see $json.stderr)" >&2
  else
    echo "remesh_bench: $tool on $name at $count failed with status $status: $(tail -n 3 "$json.stderr" 2>/dev/null)" >&2
  fi
}

suite_start=$(now_ms)
IFS=, read -r -a mesh_list <<<"$meshes"
IFS=, read -r -a count_list <<<"$counts"
mesh_index=0
for mesh in "${mesh_list[@]}"; do
  mesh_index=$((mesh_index + 1))
  source=$mesh
  if [[ ! -f $source ]]; then
    source=$data/$mesh
    [[ -f $source ]] || source=$(ls "$data/meshes/$mesh".{off,obj,ply} 2>/dev/null | head -n 1 || true)
  fi
  if [[ -z $source || ! -f $source ]]; then
    echo "remesh_bench: no mesh '$mesh' (looked in $data)" >&2
    continue
  fi
  name=$(basename "${source%.*}")
  input=$source
  if [[ $source != *.off ]]; then
    input=$work/inputs/$name.off
    "$python" "$here/remesh_measure.py" convert "$source" "$input" >/dev/null
  fi
  for count in "${count_list[@]}"; do
    echo "remesh_bench: $name at $count vertices" >&2
    if ((has_ours)); then run_tool ours "$name" "$input" "$count"; fi
    if [[ -n $baseline ]]; then run_tool baseline "$name" "$input" "$count"; fi
    run_tool cgal "$name" "$input" "$count"
    if [[ -s $work/json/${name}_${count}_cgal.tool.json ]]; then
      run_tool cgal_n "$name" "$input" "$count"
    fi
    if [[ -n $meshlab ]]; then run_tool meshlab "$name" "$input" "$count"; fi
  done
done

echo "remesh_bench: suite took $((($(now_ms) - suite_start) / 1000)) s" >&2
"$python" "$here/remesh_table.py" "$work/json" | tee "$work/table.md"
