#!/usr/bin/env bash
# The closed loop both ways (docs/closed-loop.md): the four-process system
# (`slipnav run`, iceoryx2, wall clock) and the lockstep run (`slipnav run
# --lockstep`, the same cores on sim time), seeds 1-N, classical against the
# default cost. Prints, per way and cost, the mean and std over seeds of the
# run's measures, whether the two ways' means lie inside each other's spread,
# and the paired difference of the default cost to classical with its 95 %
# t interval (over all seeds and over seeds 1-5).
#
#   bash bench/closed_loop.sh [SEEDS] [KIND] [OUT_DIR]   # defaults: 10 crater /tmp/slipnav-closed-loop
#
# About 30 s of wall time per four-process run on 2 cores (speed-up 100).
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-10}
kind=${2:-crater}
out=${3:-/tmp/slipnav-closed-loop}
mkdir -p "$out"
cargo build --release --locked -q
bin=target/release/slipnav
for seed in $(seq 1 "$seeds"); do
    for cost in classical proposed; do
        common=(--kind "$kind" --seed "$seed" --noise-seed "$seed" --cost "$cost" --svg "$out/run.svg")
        "$bin" run --lockstep "${common[@]}" --json "$out/lockstep-$kind-$cost-$seed.json" > /dev/null \
            || echo "seed $seed $cost (lockstep): exit $?"
        "$bin" run --headless "${common[@]}" --json "$out/system-$kind-$cost-$seed.json" \
            --service-prefix "closedloop$$" > /dev/null || echo "seed $seed $cost: exit $?"
    done
done
python3 - "$out" "$kind" "$seeds" <<'EOF'
import json, math, sys
out, kind, seeds = sys.argv[1], sys.argv[2], int(sys.argv[3])
T = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228,
     11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 16: 2.120, 17: 2.110, 18: 2.101, 19: 2.093}
measures = [("slip mean", lambda r: r["true_slip"]["mean"]), ("slip std", lambda r: r["true_slip"]["std"]),
            ("|rate| mean 1/s", lambda r: r["true_slip"]["rate_mean"]),
            ("|rate| std 1/s", lambda r: r["true_slip"]["rate_std"]),
            ("distance m", lambda r: r["distance_m"]), ("time s", lambda r: r["duration_s"])]
def load(way, cost, seed):
    return json.load(open(f"{out}/{way}-{kind}-{cost}-{seed}.json"))
def mean_std(v):
    m = sum(v) / len(v)
    return m, math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
runs = {(w, c): [load(w, c, s) for s in range(1, seeds + 1)] for w in ("system", "lockstep") for c in ("classical", "proposed")}
print(f"{kind}, seeds 1-{seeds}: mean (std over seeds)")
print(f"{'way':9} {'cost':10} " + " ".join(f"{n:>20}" for n, _ in measures) + "  reached")
for (w, c), rs in runs.items():
    cells = []
    for _, f in measures:
        m, s = mean_std([f(r) for r in rs])
        cells.append(f"{m:.5g} ({s:.2g})")
    print(f"{w:9} {c:10} " + " ".join(f"{x:>20}" for x in cells) + f"  {sum(r['reached_goal'] for r in rs)}/{len(rs)}")
print("\nagreement: is each way's mean inside the other's mean +- std?")
for c in ("classical", "proposed"):
    for name, f in measures:
        (ma, sa), (mb, sb) = (mean_std([f(r) for r in runs[(w, c)]]) for w in ("system", "lockstep"))
        ok = abs(ma - mb) <= sa and abs(ma - mb) <= sb
        print(f"  {c:10} {name:16} system {ma:.5g} lockstep {mb:.5g}: {'yes' if ok else 'NO'}")
for way in ("system", "lockstep"):
    for n in sorted({5, seeds}):
        if n > seeds:
            continue
        print(f"\n{way}, seeds 1-{n}: proposed against classical, paired (% of classical's mean, 95 % t interval)")
        for name, f in measures:
            a = [f(r) for r in runs[(way, "proposed")][:n]]
            b = [f(r) for r in runs[(way, "classical")][:n]]
            d = [x - y for x, y in zip(a, b)]
            m, s = mean_std(d)
            h = T.get(n - 1, 1.96) * s / math.sqrt(n)
            base = sum(b) / n
            print(f"  {name:16} {100 * m / base:+6.1f} % [{100 * (m - h) / base:+.1f}, {100 * (m + h) / base:+.1f}]")
EOF
python3 - "$out" "$kind" "$seeds" <<'EOF2'
import json, math, sys
out, kind, seeds = sys.argv[1], sys.argv[2], int(sys.argv[3])
def nearest_rank(values, q):
    v = sorted(values)
    return v[max(0, math.ceil(q * len(v)) - 1)] if v else float("nan")
for cost in ("proposed", "classical"):
    each = []
    for s in range(1, seeds + 1):
        each += json.load(open(f"{out}/system-{kind}-{cost}-{s}.json"))["latency_ms"]["each"]
    total = [e[0] for e in each]
    ipc = [e[1] for e in each]
    own = [e[0] - e[1] for e in each]
    print(f"\nsystem, {cost}: patch -> plan latency over {len(each)} patches (ms)")
    for name, v in (("end to end", total), ("IPC and wake-up", ipc), ("planner's own", own)):
        print(f"  {name:16} p50 {nearest_rank(v, 0.5):.3f}  p99 {nearest_rank(v, 0.99):.3f}  max {max(v):.3f}")
EOF2
