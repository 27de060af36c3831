#!/usr/bin/env bash
# make bench: instruction counts per flight-path operation (valgrind callgrind, the host
# build at -O2) and the bounds' figures of merit (tightness against the exact worst case).
# Writes build/bench/report.md and build/bench/report.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/bench/bench_step
out=build/bench
command -v valgrind >/dev/null || { echo "bench: valgrind not found (apt-get install valgrind)" >&2; exit 1; }
n1=2000; n2=4000
count() { # OP N -> total instructions executed
    local f="$out/cg.$1.$2"
    valgrind --tool=callgrind --callgrind-out-file="$f" "$bin" "$1" "$2" >/dev/null 2>"$f.log"
    awk '/^summary:/ {print $2}' "$f"
}
ops=(control predict-normalized predict-scaled predict-paper outputs step flight-step flight-step-aged)
json="{\"instructions_per_call\": {"
md="| operation | instructions per call |\n|---|---|\n"
for op in "${ops[@]}"; do
    i1=$(count "$op" $n1); i2=$(count "$op" $n2)
    per=$(( (i2 - i1) / (n2 - n1) ))
    printf 'bench: %-20s %6d instructions per call\n' "$op" "$per"
    md+="| $op | $per |\n"
    json+="\"$op\": $per, "
done
json="${json%, }}, "
rm -f "$out"/cg.*
# Figures of merit: bound / exact for the paper's gains (gss-design, default rule).
fom=$(.venv/bin/python - <<'PY'
import json, subprocess
rows = []
for period in (10, 60):
    d = json.loads(subprocess.check_output(["build/bin/gss-design", "--json", "--period-s", str(period)]))
    b = d["bounds"]
    def vals(x):
        return x["position_km"] + [x["longitude_deg"], x["latitude_deg"], x["radius_km"]]
    ex = vals(b["exact"])
    for name in ("discrete_default", "discrete_tight", "discrete_scaled_trace", "discrete_paper",
                 "continuous_eq28", "lyapunov_improved", "lyapunov_paper"):
        r = [v / e for v, e in zip(vals(b["methods"][name]), ex)]
        rows.append({"period_s": period, "method": name, "x": r[0], "y": r[1], "z": r[2],
                     "longitude": r[3], "latitude": r[4], "radius": r[5], "max": max(r)})
print(json.dumps(rows))
PY
)
# SIL throughput: perturbed_30d (every force on) at T = 10 s, for half a day of simulation.
sil_out=$(mktemp -d)
.venv/bin/python -m sil.run --scenario sil/scenarios/perturbed_30d.toml --period-s 10 --duration-days 0.5 \
    --out "$sil_out" --quiet >/dev/null 2>"$out/sil_bench.log" || { cat "$out/sil_bench.log" >&2; exit 1; }
thr=$(.venv/bin/python -c "import json; print('%.0f' % json.load(open('$sil_out/summary.json'))['throughput_sim_s_per_wall_s'])")
rm -rf "$sil_out"
echo "bench: SIL perturbed_30d at T = 10 s: $thr simulated s per wall s"
# Lyapunov synthesis (seed 002) on Condor-E: both methods on the same samples.
lyap=$(.venv/bin/python -m tools.lyapunov_synth.bench)
echo "bench: Lyapunov synthesis on Condor-E: $(.venv/bin/python -c "import json; d=json.loads('$lyap'); print('lp %.3f s, statistical %.3f s (%d evaluations), ratio %.0f' % (d['lp_s'], d['statistical_s'], d['statistical_evaluations'], d['ratio_statistical_over_lp']))")"
json+="\"sil_throughput_perturbed_30d_T10\": $thr, \"lyapunov_condor\": $lyap, \"tightness\": $fom}"
echo "$json" > "$out/report.json"
{
    echo "# Benchmarks"
    echo
    echo "Host x86-64, gcc -O2, instructions counted by valgrind callgrind as the difference"
    echo "between $n2 and $n1 iterations (setup cancels): \`make bench\`."
    echo
    printf '%b' "$md"
    echo
    echo "step = control command + normalized predict + outputs (the bound work of one cycle);"
    echo "flight-step = gss_flight_step in NOMINAL: validation, mode logic, command, bound update, outputs."
    echo "flight-step-aged = the same with fixes half a period old (brought to the cycle time)."
    echo
    echo "SIL throughput, perturbed_30d (EGM96 4x4, Sun, Moon, SRP) at T = 10 s over half a day,"
    echo "lockstep over LCM in a private network namespace: $thr simulated seconds per wall second."
    echo
    echo "## Lyapunov synthesis on Condor-E (seed 002)"
    echo
    .venv/bin/python -c "
import json
d = json.load(open('$out/report.json'))['lyapunov_condor']
print('Both methods on the same %d trajectories x %d times (sampling %.2f s), wall-clock, same process:' % (d['trajectories'], d['N'], d['sampling_s']))
print()
print('| method | solver wall s | J_st |')
print('|---|---|---|')
print('| lp (HiGHS) | %.3f | %g |' % (d['lp_s'], d['lp_J_st']))
print('| statistical (differential evolution, %d evaluations) | %.3f | %g |' % (d['statistical_evaluations'], d['statistical_s'], d['statistical_J_st']))
print()
print('Ratio statistical / lp: %.0f.' % d['ratio_statistical_over_lp'])
"
    echo
    echo "## Tightness (bound / exact worst case, paper's gains, alpha = 1)"
    echo
    echo "| T (s) | method | x | y | z | longitude | latitude | radius |"
    echo "|---|---|---|---|---|---|---|---|"
    .venv/bin/python -c "
import json,sys
for r in json.load(open('$out/report.json'))['tightness']:
    print('| %g | %s | %s |' % (r['period_s'], r['method'], ' | '.join('%.4g' % r[k] for k in ('x','y','z','longitude','latitude','radius'))))
"
} > "$out/report.md"
.venv/bin/python -c "
import json
for r in json.load(open('$out/report.json'))['tightness']:
    print('bench: T=%3g s %-22s max bound/exact %.4g' % (r['period_s'], r['method'], r['max']))
"
echo "bench: wrote $out/report.md and $out/report.json"
