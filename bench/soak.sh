#!/usr/bin/env bash
# The soak (README, "Soak"): not a CI test, because of its length.
#   1. one long `slipnav run` at a low speed-up while every role is
#      SIGKILLed KILLS times at random moments (a third of them within
#      0.2 s of the role's restart: its service-creation window);
#   2. FUZZ fuzzed map messages through the planner's checks;
#   3. a 10x map flood while the planner's memory is sampled.
# Usage: bench/soak.sh [KILLS per role, default 1000] [FUZZ, default 1000000] [SPEED_UP, default 2]
set -euo pipefail
cd "$(dirname "$0")/.."
KILLS=${1:-1000}
FUZZ=${2:-1000000}
SPEED=${3:-2}
CPU=${CPU:-}
[ -x /work/bin/cpu ] && CPU=/work/bin/cpu
$CPU cargo build --release --locked --quiet
B=target/release/slipnav
OUT=$(mktemp -d /tmp/slipnav-soak.XXXXXX)
PREFIX="soak$$"
DOMAIN="slipnav_soak$$_"
T=(--service-prefix "$PREFIX" --domain "$DOMAIN")

echo "== 1. $KILLS SIGKILLs per role during one run at speed-up $SPEED"
$B run --headless --speed-up "$SPEED" --timeout-s 86400 --json "$OUT/run.json" --svg "$OUT/run.svg" "${T[@]}" \
    > "$OUT/run.txt" 2> "$OUT/run.err" &
RUN=$!
declare -A killed=([planner]=0 [estimator]=0 [map-producer]=0 [sim-rover]=0)
roles=(planner estimator map-producer sim-rover)
sleep 5
total=$((KILLS * 4))
n=0
while [ "$n" -lt "$total" ] && kill -0 "$RUN" 2>/dev/null; do
    role=${roles[$((RANDOM % 4))]}
    [ "${killed[$role]}" -ge "$KILLS" ] && continue
    if $B inject kill --role "$role" --hard "${T[@]}" > /dev/null 2>&1; then
        killed[$role]=$((killed[$role] + 1))
        n=$((n + 1))
        # A third of the kills come within 0.2 s of the restart, inside
        # the creation window; the others after the role has run a while.
        if [ $((RANDOM % 3)) -eq 0 ]; then
            sleep "0.$((100 + RANDOM % 300))"
            $B inject kill --role "$role" --hard "${T[@]}" > /dev/null 2>&1 \
                && { killed[$role]=$((killed[$role] + 1)); n=$((n + 1)); }
        fi
    fi
    sleep "$((RANDOM % 2)).$((RANDOM % 10))"
done
set +e
wait "$RUN"
status=$?
set -e
echo "run exit status $status (0: the rover reached the goal)"
for role in "${roles[@]}"; do echo "  $role SIGKILLed ${killed[$role]} times"; done
python3 - "$OUT/run.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
f = r["faults"]
exits = f["role_exits"]
planner_exits = sum(1 for e in exits if e["role"] == "planner")
print(f"  reached_goal {r['reached_goal']}, distance {r['distance_m']:.1f} m, wall {r['wall_s']:.0f} s")
print(f"  role restarts {f['role_restarts']}, of them planner {planner_exits}, stale plans {f['stale_plans']}, "
      f"hold plans {r['hold_plans']}, truncated plans {r['truncated_plans']}")
print(f"  role exits not caused by a kill: {sum(1 for e in exits if 'signal: 9' not in e['status'])}")
PY

echo "== 2. $FUZZ fuzzed map messages through the planner's checks"
$CPU cargo bench --locked --quiet --bench fuzz_maps -- "$FUZZ"

echo "== 3. a 10x map flood (30 Hz for 60 s) against a running system"
$B run --headless --speed-up 20 --timeout-s 600 --svg "$OUT/flood.svg" "${T[@]}" > /dev/null 2>&1 &
RUN=$!
sleep 8
pid=$($B health --json --count 1 "${T[@]}" | python3 -c 'import json,sys; print([r["pid"] for r in json.load(sys.stdin)["roles"] if r["role"]=="planner"][0])')
before=$(awk '/VmRSS/ {print $2}' "/proc/$pid/status")
$B inject flood --rate-hz 30 --seconds 60 "${T[@]}" > /dev/null
after=$(awk '/VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo gone)
kill -TERM "$RUN" 2>/dev/null || true
wait "$RUN" 2>/dev/null || true
echo "planner RSS before the flood ${before} KiB, after ${after} KiB"
rm -rf "$OUT"
