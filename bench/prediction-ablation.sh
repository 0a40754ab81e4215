#!/usr/bin/env bash
# FCT with Kalman prediction against FCT without it (issue 4's ablation), over many seeds, at the
# sequences' frame rate and at 1/2 and 1/4 of it, on three sets of sequences:
#   shared     the five OTB/VOT sequences of $AQUAVIS_DATA/tracking (skipped when AQUAVIS_DATA is unset)
#   eight      12 synthetic scenes on the smooth figure-of-eight path (scene seeds 2-7, fish speed 1 and 2)
#   wander     32 synthetic scenes on burst-and-glide paths (scene seeds 1-16, fish speed 1 and 2)
# all 200 frames of 320x240 at 15 fps (the synthetic ones). The tracker's own options go after the script's
# name (e.g. `--kalman cv --process-noise 10`); with none, `--kalman imm` (FCT's default is no prediction since
# issue 15, which has no ablation).
#
#   bench/prediction-ablation.sh [track options...]     (AQUAVIS=path/to/aquavis, OUT=folder, SEEDS=N)
#
# Prints one ablation line per set and frame step (eval track --seeds: the mean AUC difference of
# prediction minus none, its range over the seeds, and on how many seeds prediction is higher) and keeps
# every eval's full table in $OUT. About 15 minutes on a 2-vCPU VM with the default 10 seeds.
set -euo pipefail
cd "$(dirname "$0")/.."
aquavis=${AQUAVIS:-$PWD/build/aquavis}
out=${OUT:-$PWD/prediction-ablation}
seeds=${SEEDS:-10}
[ $# -gt 0 ] || set -- --kalman imm
[ -x "$aquavis" ] || { echo "prediction-ablation: no aquavis binary at $aquavis (set AQUAVIS)" >&2; exit 2; }
mkdir -p "$out/eight" "$out/wander"

scene() {  # scene DIR ARGS...: written once, reused by later runs
  local dir=$1
  shift
  [ -f "$dir/groundtruth_rect.txt" ] || "$aquavis" scene "$dir" --frames 200 "$@" >>"$out/scenes.log" 2>&1 ||
    { tail -n 5 "$out/scenes.log" >&2; exit 1; }
}
for seed in 2 3 4 5 6 7; do
  for speed in 1 2; do scene "$out/eight/seed${seed}_speed$speed" --seed "$seed" --speed "$speed"; done
done
for seed in $(seq 1 16); do
  for speed in 1 2; do scene "$out/wander/seed${seed}_speed$speed" --path wander --seed "$seed" --speed "$speed"; done
done

sets=(eight wander)
[ -n "${AQUAVIS_DATA:-}" ] && [ -d "$AQUAVIS_DATA/tracking" ] && sets=(shared "${sets[@]}")
for set in "${sets[@]}"; do
  if [ "$set" = shared ]; then dirs=("$AQUAVIS_DATA"/tracking/*/); else dirs=("$out/$set"/*/); fi
  for step in 1 2 4; do
    table="$out/$set-step$step.txt"
    "$aquavis" eval track "${dirs[@]}" --backend cpu --seeds "$seeds" --frame-step "$step" "$@" >"$table" 2>&1
    printf '%-7s frame step %s: %s\n' "$set" "$step" "$(tail -n 1 "$table")"
  done
done
