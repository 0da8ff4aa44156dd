#!/usr/bin/env bash
# The soak (docs/faults.md, "Soak"): not a CI test, because of its length.
#   1. one long `slipnav run` while every role is SIGKILLed KILLS times at
#      random moments; a third of the kill events are a pair: a kill, then
#      a kill of the restarted process 0 to 150 ms after it appeared (its
#      service-creation window). Between the kills, STOPS times per role
#      a live role is stopped (SIGSTOP) for 0.1 to 1.5 s and continued
#      (SIGCONT). The run must reach the goal, every role exit must be one
#      of the kills (a stop ends none), no role may go 60 s without a
#      heartbeat (a hang), and the planner's map at the end must be the
#      producer's knowledge (no terrain lost);
#   2. FUZZ fuzzed map messages through the planner's checks
#      (bench/fuzz_maps.rs);
#   3. a 30 Hz map flood for 60 s against a running system while the
#      planner's memory is sampled every second.
# Usage: bench/soak.sh [KILLS per role, default 100] [FUZZ, default 1000000]
#                      [SPEED_UP, default 5] [KILL_S, default 300]
#                      [STOPS per role, default 10]
# The kills are paced to land within KILL_S seconds of wall time after the
# first 10 s (the gap before each event is drawn uniformly from 0 to twice
# the time left over the events left), so the mission must last longer:
# RUN_ARGS (environment) adds options to the soak's `slipnav run`, by
# default none (the 20 m crater, (1, 1) to (18, 18)): about 2,260 s of sim
# time, about 450 s of wall time at speed-up 5 without faults, so the kills
# end about 150 s before the goal. The soak checks that the last kill came
# before the goal. The run gives up after RUN_TIMEOUT_S (default
# 2 * KILL_S + 1200) s. For 1,000 kills per role in one run, a slower
# mission: `bench/soak.sh 1000 1000000 0.7 3000 100` (the same mission at
# speed-up 0.7, about 3,230 s of wall time without faults; docs/faults.md).
# The builds and the legs take both cores: on a shared machine run the
# whole script under the machine's CPU lock (for example `flock /tmp/cpu.lock bench/soak.sh`);
# it takes no lock itself.
# Exit status 0 only when every leg passed.
set -euo pipefail
cd "$(dirname "$0")/.."
KILLS=${1:-100}
FUZZ=${2:-1000000}
SPEED=${3:-5}
KILL_S=${4:-300}
STOPS=${5:-10}
RUN_ARGS=${RUN_ARGS:-}
RUN_TIMEOUT_S=${RUN_TIMEOUT_S:-$(python3 -c "print(int(2 * float('$KILL_S') + 1200))")}
cargo build --release --locked --quiet
cargo bench --locked --quiet --bench fuzz_maps --no-run
OUT=$(mktemp -d /tmp/slipnav-soak.XXXXXX)
# A copy of the binary: a rebuild while the soak runs must not change the
# roles it restarts.
cp target/release/slipnav "$OUT/slipnav"
B=$OUT/slipnav
PREFIX="soak$$"
DOMAIN="slipnav_soak$$_"
T=(--service-prefix "$PREFIX" --domain "$DOMAIN")
failed=0
echo "soak output in $OUT"

echo "== 1. $KILLS SIGKILLs and $STOPS stops per role during one run at speed-up $SPEED (${RUN_ARGS:-the default mission}), paced to land within $KILL_S s"
# shellcheck disable=SC2086
$B run --headless --speed-up "$SPEED" --timeout-s "$RUN_TIMEOUT_S" $RUN_ARGS --json "$OUT/run.json" --svg "$OUT/run.svg" "${T[@]}" \
    > "$OUT/run.txt" 2> "$OUT/run.err" &
RUN=$!
python3 - "$RUN" "$KILLS" "$KILL_S" "$OUT/kills.json" "$STOPS" <<'PY'
import json, os, random, signal, sys, time

run_pid, kills, kill_s, out = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
stops = int(sys.argv[5])
ROLES = ["planner", "estimator", "map-producer", "sim-rover"]
WINDOW_S = 0.150
rng = random.Random(15)
# A process is its pid and its start time (field 22 of /proc/PID/stat): over
# an hour of restarts and a shared machine's builds the kernel re-uses pids
# (pid_max is often 32768), so a pid alone could name another process.
others = set()  # (pid, start) seen that are not roles of this run
known = {}      # (pid, start) -> (role, first seen, monotonic s)

def scan():
    """The run's live role processes: role -> ((pid, start), first seen)."""
    live = {}
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        pid = int(name)
        try:
            with open(f"/proc/{pid}/stat") as f:
                stat = f.read()
            rest = stat[stat.rindex(")") + 2:].split()
            state, ppid, start = rest[0], int(rest[1]), int(rest[19])
            proc = (pid, start)
            if proc in others:
                continue
            if ppid != run_pid:
                # Reparented or not ours.
                if proc not in known:
                    others.add(proc)
                continue
            if proc not in known:
                with open(f"/proc/{pid}/cmdline", "rb") as f:
                    argv = f.read().split(b"\0")
                role = argv[1].decode() if len(argv) > 1 else ""
                if role not in ROLES:
                    # Forked but not yet exec'd: look again next time.
                    continue
                known[proc] = (role, time.monotonic())
            if state != "Z" and proc not in killed:
                role, seen = known[proc]
                live[role] = (proc, seen)
        except (OSError, ValueError, IndexError):
            continue
    return live

def running():
    try:
        with open(f"/proc/{run_pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False

count = {r: 0 for r in ROLES}
stopped = {r: 0 for r in ROLES}
stopped_s = {r: 0.0 for r in ROLES}
window = {r: [] for r in ROLES}
age = {r: [] for r in ROLES}
started = time.monotonic()

# Processes sent a SIGKILL: a killed process is not a zombie at once (it
# tears down its mappings first), and a kill sent to it again would be
# counted but kill nothing (the soak of 2026-12-17 counted 400 kills where
# the launcher saw 398 exits).
killed = set()

def kill(role, proc, seen):
    if proc in killed:
        return False
    killed.add(proc)
    try:
        os.kill(proc[0], signal.SIGKILL)
    except OSError:
        return False
    count[role] += 1
    age[role].append(time.monotonic() - seen)
    return True

def wait_new(role, old, limit_s=30.0):
    """The restarted process of `role` (not `old`), as soon as it appears."""
    end = time.monotonic() + limit_s
    while time.monotonic() < end and running():
        live = scan()
        if role in live and live[role][0] != old:
            return live[role]
        time.sleep(0.003)
    return None

def events_left():
    return sum(kills - count[r] + stops - stopped[r] for r in ROLES)

# Let the system start and the rover drive first.
time.sleep(10)
killing_from = time.monotonic()
while running() and events_left() > 0:
    choices = [(r, "kill") for r in ROLES if count[r] < kills] + [(r, "stop") for r in ROLES if stopped[r] < stops]
    # Weighted by what is left, so kills and stops spread over the time.
    weights = [kills - count[r] if kind == "kill" else stops - stopped[r] for r, kind in choices]
    role, kind = rng.choices(choices, weights)[0]
    live = scan()
    if role in live:
        proc, seen = live[role]
        pid = proc[0]
        if kind == "stop":
            pause = rng.uniform(0.1, 1.5)
            try:
                os.kill(pid, signal.SIGSTOP)
                time.sleep(pause)
                os.kill(pid, signal.SIGCONT)
                stopped[role] += 1
                stopped_s[role] += pause
            except OSError:
                pass
        elif kill(role, proc, seen) and rng.random() < 1 / 3 and count[role] < kills:
            # Inside the creation window of the restarted process.
            new = wait_new(role, proc)
            if new is not None:
                time.sleep(rng.uniform(0.0, WINDOW_S))
                if kill(role, *new):
                    window[role].append(age[role][-1])
    # A third of the kills are pairs: 3/4 of an event per kill left.
    left = sum((kills - count[r]) * 0.75 + stops - stopped[r] for r in ROLES)
    gap = max(0.0, killing_from + kill_s - time.monotonic()) / max(left, 1.0)
    time.sleep(rng.uniform(0.0, 2 * gap))
last_kill_s = time.monotonic() - started
# Every event done while the mission still ran (not cut short by its end).
before_end = running() and events_left() == 0
while running():
    time.sleep(0.5)
json.dump({"kills": count, "stops": stopped, "stopped_s": stopped_s, "window_kills": {r: len(w) for r, w in window.items()},
           "window_age_ms": {r: [min(w) * 1e3, sorted(w)[len(w) // 2] * 1e3, max(w) * 1e3] if w else None
                             for r, w in window.items()},
           "killing_s": last_kill_s, "before_end": before_end, "run_s": time.monotonic() - started}, open(out, "w"))
PY
set +e
wait "$RUN"
status=$?
set -e
echo "run exit status $status (0: the rover reached the goal)"
python3 - "$OUT/run.json" "$OUT/kills.json" "$KILLS" "$STOPS" <<'PY' || failed=1
import collections, json, sys
r = json.load(open(sys.argv[1]))
k = json.load(open(sys.argv[2]))
kills, stops = int(sys.argv[3]), int(sys.argv[4])
f = r["faults"]
exits = collections.Counter(e["role"] for e in f["role_exits"])
not_killed = [e for e in f["role_exits"] if "signal: 9" not in e["status"]]
ok = True
def check(good, line):
    global ok
    ok &= bool(good)
    print(("  ok   " if good else "  FAIL ") + line)
for role, n in k["kills"].items():
    a = k["window_age_ms"][role]
    window = f", {k['window_kills'][role]} of them 0 to 150 ms after the restart (age {a[0]:.0f} / {a[1]:.0f} / {a[2]:.0f} ms min / median / max)" if a else ""
    check(n == kills and exits[role] == n and k["stops"][role] == stops,
          f"{role}: SIGKILLed {n} times{window}; stopped and continued {k['stops'][role]} times "
          f"({k['stopped_s'][role]:.1f} s stopped); the launcher saw {exits[role]} exits")
check(k["before_end"],
      f"the last kill or stop {k['killing_s']:.0f} s after the start (the first at 10 s), before the goal; the run {k['run_s']:.0f} s")
check(r["reached_goal"], f"outcome {r['outcome']}: {r['distance_m']:.1f} m in {r['duration_s']:.0f} s sim time, {r['wall_s']:.0f} s wall, "
      f"{r['goal_miss_m'] if r['goal_miss_m'] is not None else float('nan'):.3f} m from the goal in force")
check(r["goal_regressions"] == 0, f"plans naming an older goal than the goal in force (a planner that forgot it): {r['goal_regressions']}")
check(not not_killed, f"role exits not caused by a kill: {len(not_killed)} {not_killed[:3]}")
silence = f["silence_max_s"]
check(all(s < 60.0 for s in silence.values()),
      "longest time without a heartbeat from any process of a role (restarts included; a hang: 60 s or more): "
      + ", ".join(f"{role} {s:.2f} s" for role, s in silence.items()))
check(f["map_rebuilds_max"] == 1, f"full rebuilds of one planner process at most {f['map_rebuilds_max']} (1: built once)")
check(f["observed_drops"] == 0, f"plans with fewer observed cells than an earlier plan of the same planner: {f['observed_drops']}")
kn = r["knowledge"]
held = kn["held"]
check(held is not None and kn["revealed"] - held <= 2,
      f"terrain: the planner's last map is the prior with the first {held} of the {kn['revealed']} revealed rectangles"
      + (" (the newest were on their way)" if held is not None and held < kn["revealed"] else ""))
print(f"  role restarts {f['role_restarts']}, stale plans {f['stale_plans']}, degraded plans {f['degraded_plans']}, "
      f"hold plans {r['hold_plans']}, truncated plans {r['truncated_plans']}, holding states {r['holding_states']}, "
      f"rejected inputs {f['rejected_inputs']} {f['rejected_by_reason']}")
sys.exit(0 if ok and r["exit_code"] == 0 else 1)
PY
left=$(find /dev/shm -maxdepth 1 -name "${DOMAIN}*" 2>/dev/null | wc -l)
echo "  iceoryx2 files of the domain left in /dev/shm after the run: $left"
mended=$(grep -c "left by a dead creator" "$OUT/run.err" || true)
echo "  times a process removed empty shared-memory files left by a killed creator: $mended"

echo "== 2. $FUZZ fuzzed map messages through the planner's checks"
cargo bench --locked --quiet --bench fuzz_maps -- "$FUZZ" || failed=1

echo "== 3. a 30 Hz map flood for 60 s against a running system (speed-up 10: the mission outlasts the flood)"
T=(--service-prefix "${PREFIX}f" --domain "$DOMAIN")
$B run --headless --speed-up 10 --timeout-s 600 --svg "$OUT/flood.svg" "${T[@]}" > "$OUT/flood.txt" 2>&1 &
RUN=$!
pid=
for _ in $(seq 60); do
    pid=$($B health --json --count 1 "${T[@]}" 2> /dev/null \
        | python3 -c 'import json,sys; print([r["pid"] for r in json.load(sys.stdin)["roles"] if r["role"]=="planner"][0])' 2> /dev/null) && break
    sleep 1
done
rss() { awk '/VmRSS/ {print $2}' "/proc/$pid/status" 2> /dev/null || echo 0; }
sample() { for _ in $(seq "$1"); do rss; sleep 1; done; }
before=$(sample 10 | sort -n | tail -1)
$B inject "${T[@]}" flood --rate-hz 30 --seconds 60 > "$OUT/flood-inject.txt" &
FLOOD=$!
during=$(sample 60 | sort -n | tr '\n' ' ')
wait "$FLOOD" || failed=1
after=$(rss)
kill -TERM "$RUN" 2> /dev/null || true
wait "$RUN" 2> /dev/null || true
python3 - "$before" "$after" "$during" "$(cat "$OUT/flood-inject.txt")" <<'PY' || failed=1
import sys
before, after = int(sys.argv[1]), int(sys.argv[2])
during = [int(x) for x in sys.argv[3].split()]
grew = max(during + [after]) - before
print(f"  {sys.argv[4]}")
print(f"  planner RSS: {before} KiB before (the most of 10 s), {min(during)} to {max(during)} KiB during, {after} KiB after")
good = before > 0 and grew <= 2048
print(("  ok   " if good else "  FAIL ") + f"grew by at most {grew} KiB (flat: 2 MiB or less)")
sys.exit(0 if good else 1)
PY
echo "soak output kept in $OUT"
exit $failed
