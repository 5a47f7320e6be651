#!/usr/bin/env bash
# CPU time of `bluedart remesh` against a base build of it and CGAL's isotropic_remeshing, and
# the remesh's own quality figures over several seeds, for a change that claims speed without
# a loss. Not part of `make test` or CI; bench/remesh_bench.sh is the side-by-side comparison
# judged by an outside instrument, this one the before/after on one machine.
#
# Every case (mesh, N) runs base, new and CGAL one after the other, REPEATS times, and keeps
# each tool's median CPU time (user + sys of the whole command, bash's `time`: reading and
# writing included, on one thread), so that the load of a shared machine falls on all three
# alike. bluedart runs with --no-hausdorff there; the quality runs after (seeds SEEDS) measure
# the Hausdorff distance in the report and are not timed.
#   ours:  bluedart remesh IN -n N -o OUT.off --seed S --threads T --report R.json $OURS_FLAGS
#   cgal:  cgal_remesh IN N OUT.off (bench/cgal_remesh.cpp, as bench/remesh_bench.sh builds it)
#
# usage: BASE=path/to/old/bluedart bench/remesh_cpu.sh [BUILD_DIR]     (default: ./build)
#   env: BLUEDART (the new CLI; BUILD_DIR/client/bluedart), BASE (required), MESHES (names in
#        ../shared/data/meshes, OFF or OBJ; bunny,fandisk,armadillo,block), COUNTS
#        (2000,20000), REPEATS (3), SEEDS (1,2,3), THREADS (1), OURS_FLAGS (empty: the default
#        mode), CGAL (BUILD_DIR/bench-cgal/cgal_remesh; skipped when absent), OUT_DIR (keeps
#        inputs, outputs and reports; default a temporary directory removed at exit)
# Prints one markdown table: CPU seconds and ratios, then per build the vertex count, the
# share of angles below 30 degrees away from small-angled corners, the minimum angle, the mean
# Hausdorff distance over the diagonal (over SEEDS) and components / Euler characteristic.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
data=${BLUEDART_SHARED_DATA_DIR:-$root/../shared/data}
new=${BLUEDART:-$build/client/bluedart}
base=${BASE:?set BASE to the bluedart CLI to compare against}
meshes=${MESHES:-bunny,fandisk,armadillo,block}
counts=${COUNTS:-2000,20000}
repeats=${REPEATS:-3}
seeds=${SEEDS:-1,2,3}
threads=${THREADS:-1}
ours_flags=${OURS_FLAGS:-}
cgal=${CGAL:-$build/bench-cgal/cgal_remesh}
for binary in "$new" "$base"; do
  [[ -x $binary ]] || { echo "remesh_cpu: $binary is not an executable" >&2; exit 2; }
done
[[ -x $cgal ]] || { echo "remesh_cpu: no $cgal: CGAL skipped" >&2; cgal=""; }
python=python3  # the conversion needs Open3D and numpy (Debian's python3-open3d)
[[ -x /usr/bin/python3 ]] && python=/usr/bin/python3

if [[ -n ${OUT_DIR:-} ]]; then
  work=$OUT_DIR
  mkdir -p "$work"
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi

# CPU seconds (user + sys) of one command, its output discarded.
cpu_seconds() {
  local TIMEFORMAT='%U %S' times
  times=$({ time "$@" >/dev/null 2>&1; } 2>&1) || { echo "remesh_cpu: failed: $*" >&2; exit 1; }
  awk '{ printf "%.3f", $1 + $2 }' <<<"$times"
}
median() { tr -s ' ' '\n' <<<"$*" | grep . | sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
field() { "$python" -c "import json, sys; r = json.load(open(sys.argv[1]))
for k in sys.argv[2].split('.'): r = r[k]
print(r)" "$1" "$2"; }

echo "| mesh | N | base s | new s | new / base | CGAL s | new / CGAL | vertices | away | min angle | Hausdorff / diag | comp / Euler |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- | --- | --- | --- |"
IFS=, read -r -a mesh_list <<<"$meshes"
IFS=, read -r -a count_list <<<"$counts"
IFS=, read -r -a seed_list <<<"$seeds"
for name in "${mesh_list[@]}"; do
  input=""
  for ext in off obj ply; do
    [[ -f $data/meshes/$name.$ext ]] && { input=$data/meshes/$name.$ext; break; }
  done
  [[ -n $input ]] || { echo "remesh_cpu: no mesh $name in $data/meshes" >&2; exit 2; }
  cgal_input=$input
  if [[ -n $cgal && $input != *.off ]]; then  # CGAL reads OFF: the welded conversion
    cgal_input=$work/$name.off
    [[ -s $cgal_input ]] || "$python" "$here/remesh_measure.py" convert "$input" "$cgal_input" >/dev/null
  fi
  for count in "${count_list[@]}"; do
    declare -A times=([base]="" [new]="" [cgal]="")
    for _ in $(seq "$repeats"); do
      for tool in base new; do
        binary=$base
        [[ $tool == new ]] && binary=$new
        # shellcheck disable=SC2086  # OURS_FLAGS is a list of flags
        times[$tool]+=" $(cpu_seconds "$binary" remesh "$input" -n "$count" -o "$work/out.off" \
          --seed "${seed_list[0]}" --threads "$threads" --no-hausdorff $ours_flags)"
      done
      if [[ -n $cgal ]]; then
        times[cgal]+=" $(cpu_seconds "$cgal" "$cgal_input" "$count" "$work/out.off")"
      fi
    done
    base_s=$(median "${times[base]}")
    new_s=$(median "${times[new]}")
    cgal_s=-
    over_cgal=-
    if [[ -n $cgal ]]; then
      cgal_s=$(median "${times[cgal]}")
      over_cgal=$(awk -v a="$new_s" -v b="$cgal_s" 'BEGIN { printf "%.2f", a / b }')
    fi
    # Quality: both builds over the seeds, from their reports.
    quality=()
    for tool in base new; do
      binary=$base
      [[ $tool == new ]] && binary=$new
      hausdorff_sum=0
      for seed in "${seed_list[@]}"; do
        report=$work/${name}_${count}_${tool}_$seed.json
        # shellcheck disable=SC2086
        "$binary" remesh "$input" -n "$count" -o "$work/${name}_${count}_${tool}_$seed.off" \
          --seed "$seed" --threads 2 --report "$report" $ours_flags >/dev/null 2>&1
        hausdorff_sum=$(awk -v a="$hausdorff_sum" -v b="$(field "$report" hausdorff_over_diagonal)" \
          'BEGIN { print a + b }')
      done
      report=$work/${name}_${count}_${tool}_${seed_list[0]}.json
      faces=$(field "$report" face_count)
      away=$(field "$report" angles.below_30_away_from_sharp_corners)
      quality+=("$(field "$report" vertex_count)"
        "$(awk -v a="$away" -v f="$faces" 'BEGIN { printf "%.2f%%", 100 * a / (3 * f) }')"
        "$(awk -v a="$(field "$report" angles.min_degrees)" 'BEGIN { printf "%.1f", a }')"
        "$(awk -v s="$hausdorff_sum" -v n="${#seed_list[@]}" 'BEGIN { printf "%.3f%%", 100 * s / n }')"
        "$(field "$report" topology.output_components)/$(field "$report" topology.output_euler)")
    done
    printf '| %s | %s | %s | %s | %s | %s | %s | %s / %s | %s / %s | %s / %s | %s / %s | %s / %s |\n' \
      "$name" "$count" "$base_s" "$new_s" \
      "$(awk -v a="$new_s" -v b="$base_s" 'BEGIN { printf "%.2f", a / b }')" "$cgal_s" "$over_cgal" \
      "${quality[0]}" "${quality[5]}" "${quality[1]}" "${quality[6]}" "${quality[2]}" \
      "${quality[7]}" "${quality[3]}" "${quality[8]}" "${quality[4]}" "${quality[9]}"
    unset times
  done
done
