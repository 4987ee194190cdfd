#!/usr/bin/env bash
# GPU figures of the open issues, in priority order, within one device call (<= 600 s); every
# step writes under $OUT as it finishes, so a call cut short keeps what it did. Run again to
# continue the deck (resumable) and to reach the later steps.
#   [RESULTS=dir] [STEPS="bench breakwater ..."] [PAPER_SETS="--set density_band=0.15"] OUT=runs/gpu bash tools/gpu_session.sh [deadline_seconds, default 585]
# On the device machine: `RESULTS=$OUT OUT=/tmp/gpu bash tools/gpu_session.sh 500` (RESULTS first:
# in `OUT=/tmp/gpu RESULTS=$OUT` bash expands $OUT after the first assignment, to /tmp/gpu).
# OUT is the working folder (keep it across calls on a warm machine, e.g. /tmp/gpu); the small
# results (json, logs, npz, tgz; a tgz over 15 MB in parts NAME.tgz_partaa, ...: cat them) are copied to RESULTS (the device call's $OUT) after every step.
# Steps (skipped when their result is already in $OUT from an earlier call on this machine):
#   bench (walls case, all sizes, CUDA, profile; baselines: one ghost lane, one and eight rate lanes) -> breakwater 10 s (paper case, s/4) ->
#   device tests -> cost comparison (2 s) -> horizontal deck (paper resolution, resumable) ->
#   validation (still tank, thin wall full size, dam break, flume pairs); STEPS picks a subset
#   (in this order whatever the order given).
set -u
OUT=${OUT:-runs/gpu}
RESULTS=${RESULTS:-$OUT}
DEADLINE=$(( $(date +%s) + ${1:-585} ))
mkdir -p "$OUT"
L="$OUT/session.log"
export PYTHONUNBUFFERED=1
left() { echo $(( DEADLINE - $(date +%s) )); }
split_big() { for f in "$OUT"/*.tgz; do [ -e "$f" ] && [ "$(stat -c %s "$f")" -gt 15000000 ] && \
  split -b 15000000 "$f" "${f}_part" && rm "$f"; done; }
sync_out() { split_big; [ "$RESULTS" = "$OUT" ] || { mkdir -p "$RESULTS"; cp -u "$OUT"/*.json "$OUT"/*.log "$OUT"/*.tgz "$OUT"/*.npz "$OUT"/*.tgz_part* "$RESULTS"/ 2>/dev/null; }; }
step() {  # step NAME MAX_SECONDS DONE_FILE command...
  local name=$1 max=$2 done=$3; shift 3
  [ -e "$done" ] && { echo "== $name: done before" >> "$L"; return; }
  local t=$(left); [ "$t" -gt "$max" ] && t=$max
  [ "$t" -lt 20 ] && { echo "== $name: no time left" >> "$L"; return; }
  echo "== $name (limit ${t} s) $(date +%T)" >> "$L"
  timeout "$t" "$@" >> "$L" 2>&1; echo "rc=$? $(date +%T)" >> "$L"
  sync_out
}
STEPS=${STEPS:-"bench baselines breakwater devices compare deck diag still wall dam flume"}
want() { case " $STEPS " in *" $1 "*) return 0;; *) return 1;; esac; }
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv >> "$L" 2>&1
git log -1 --format='commit %h %s' >> "$L" 2>/dev/null
want devices && step devices 90 "$OUT/devices_done" sh -c "python3 -m pytest -q -s -rs -p no:cacheprovider tests/test_devices.py \
  > $OUT/devices.log 2>&1; tail -3 $OUT/devices.log; touch $OUT/devices_done"
# the tiled ghost MLS is new on CUDA: if the device tests fail, run the rest with one thread per slot
grep -Eq "failed|error" "$OUT/devices.log" 2>/dev/null && { export WSPH_GHOST_LANES=1; echo "== devices failed: WSPH_GHOST_LANES=1" >> "$L"; }
want bench && step bench 150 "$OUT/bench_walls.json" python3 tools/bench.py --case walls --devices cuda --profile \
  --target-seconds 1 --out "$OUT/bench_walls.json"
want baselines && [ -z "${WSPH_GHOST_LANES:-}" ] && step bench_lanes1 60 "$OUT/bench_walls_lanes1.json" env WSPH_GHOST_LANES=1 \
  python3 tools/bench.py --case walls --devices cuda --profile --sizes 8e4 1.3e6 --target-seconds 1 --out "$OUT/bench_walls_lanes1.json"
want bench && step bench_rates1 60 "$OUT/bench_walls_rates1.json" env WSPH_RATE_LANES=1 \
  python3 tools/bench.py --case walls --devices cuda --profile --sizes 8e4 3.2e5 1.3e6 --target-seconds 1 --out "$OUT/bench_walls_rates1.json"
want baselines && step bench_rates8 60 "$OUT/bench_walls_rates8.json" env WSPH_RATE_LANES=8 \
  python3 tools/bench.py --case walls --devices cuda --profile --sizes 2e4 8e4 3.2e5 --target-seconds 1 --out "$OUT/bench_walls_rates8.json"
want breakwater && step breakwater 200 "$OUT/breakwater/summary_done" sh -c "python3 tools/paper_cases.py run --case breakwater \
  --device cuda --out $OUT/breakwater --t-end 10 --segment 1.0 ${PAPER_SETS:-} --silent && touch $OUT/breakwater/summary_done"
want breakwater && { [ -e "$OUT/breakwater.tgz" ] || { [ -e "$OUT/breakwater/summary_done" ] && \
  tar czf "$OUT/breakwater.tgz" --exclude=checkpoints -C "$OUT" breakwater; sync_out; }; }
want compare && step compare 400 "$OUT/compare_ghosts_h100.json" python3 tools/compare_ghosts.py --device cuda --t-end 2.0 \
  --out "$OUT/compare_ghosts_h100.json"
want deck && step deck ${DECK_LIMIT:-590} "$OUT/deck.tgz" sh -c "python3 tools/paper_cases.py run --case deck --device cuda --out /tmp/deck \
  --segment 0.3 ${PAPER_SETS:-} --wall-limit \$(( ${DECK_LIMIT:-590} < $DEADLINE - \$(date +%s) ? ${DECK_LIMIT:-590} - 40 : $DEADLINE - \$(date +%s) - 40 )) --silent; rc=\$?; \
  tar czf $OUT/deck_partial.tgz --exclude=checkpoints -C /tmp deck; [ \$rc = 0 ] && mv $OUT/deck_partial.tgz $OUT/deck.tgz; exit \$rc"
want diag && step diag 200 "$OUT/diag_breakwater.npz" python3 tools/diag_failure.py scenes/perforated_breakwater.py \
  --t-start 5.80 --t-end 6.30 --box 3.30,3.62,0.25,0.60 --every 0.0002 --frames 80 --device cuda --out "$OUT/diag_breakwater.npz"
want still && step still 120 "$OUT/results_full_still.json" python3 tools/validate.py run --size full --device cuda --only still --out "$OUT"
want wall && step wall 150 "$OUT/results_full_wall.json" python3 tools/validate.py run --size full --device cuda --only wall --out "$OUT"
want dam && step dam 100 "$OUT/results_full_dam.json" python3 tools/validate.py run --size full --device cuda --only dam --out "$OUT"
want flume && step flume 300 "$OUT/results_full_flume.json" python3 tools/validate.py run --size full --device cuda --only flume --out "$OUT"
echo "== end $(date +%T), $(left) s left" >> "$L"
sync_out
