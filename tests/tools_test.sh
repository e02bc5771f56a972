#!/usr/bin/env bash
# End-to-end tests of khsph-run, khsph-amplitude and khsph-dump on a tiny case:
# outputs are checked for content, and every bad input must give one clear
# message and exit code 2 (never a crash, never a partial output left as good).
# Usage: tools_test.sh TOOLS_DIR EXAMPLE_CASES_DIR
set -u
T=$(cd "$1" && pwd)
CASES=$(cd "$2" && pwd)
RUN=$T/khsph-run AMP=$T/khsph-amplitude DUMP=$T/khsph-dump
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "ok: $1"; }
bad() { fail=$((fail + 1)); echo "FAIL: $1"; }

# expect CODE "needle in stderr" description -- command...
expect() {
    local code=$1 needle=$2 what=$3
    shift 3
    local out rc
    out=$("$@" 2>&1 >/dev/null)
    rc=$?
    if [ "$rc" -eq "$code" ] && [[ "$out" == *"$needle"* ]] && [ "$(echo "$out" | grep -c .)" -ge 1 ]; then
        ok "$what (exit $rc: $(echo "$out" | head -1))"
    else
        bad "$what: exit $rc (want $code), message '$out' (want '$needle')"
    fi
}

cat > case.ini <<'EOF'
# tiny KHI case for the tool tests (the paper's scheme)
scheme = paper
nx = 20
density_ratio = 2
ri_carrier = gravity
richardson = 0.2
t_star_end = 0.2
snapshot_every = 0.1
sample_every = 1
EOF

# js SUMMARY EXPR: a Python expression over the JSON file's object j, printed
js() { python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))' "$1" "$2"; }

# ---- khsph-run ----
if "$RUN" case.ini --out run --quiet; then ok "khsph-run tiny case exits 0"; else bad "khsph-run tiny case"; fi
grep -q '"status": "ok"' run/summary.json && ok "summary status ok" || bad "summary status"
grep -q '"richardson": 0.2' run/summary.json && ok "summary records Ri" || bad "summary Ri"
grep -q '"G_e_walls": 2.6' run/summary.json && ok "summary has linear theory" || bad "summary theory"
grep -q '"warnings": \["density deviation 0.0[0-9]* above the weakly-compressible 1 %"' run/summary.json &&
    ok "summary flags the density deviation above 1 % (stable but wrong indicator)" || bad "quality warnings"
nsnap=$(ls run/snapshots/*.h5 | wc -l)
[ "$nsnap" -eq 3 ] && ok "3 snapshots at t* = 0, 0.1, 0.2" || bad "snapshot count $nsnap"
grep -q 'snapshots/snap_000002.h5:/x' run/snapshots.xdmf && ok "XDMF lists the snapshots" || bad "xdmf"
head -1 run/amplitude.csv | grep -q '^step,t,tstar,amplitude,amplitude_halfheight,kinetic_energy' &&
    ok "amplitude.csv header" || bad "amplitude.csv header"
rows=$(($(wc -l < run/amplitude.csv) - 1))
[ "$rows" -gt 5 ] && ok "amplitude.csv has $rows samples" || bad "amplitude.csv rows $rows"
ls run/snapshots | grep -q tmp && bad "temporary files left behind" || ok "no temporary files left"

# ---- the extractor reproduces the runner's amplitudes from its snapshots ----
# (every step is sampled here, so every snapshot's time is a row of amplitude.csv)
# The runner uses particle volumes 1/psi, the snapshot mass/density = 1/psi to
# 1 ulp; the Fourier sum cancels to zeta ~ 0.04 out of a heavy volume ~ 0.5,
# so round-off of ~25 * 1e-16 per term: bound 1e-10 relative.
"$AMP" --csv run/snapshots/*.h5 > amp.csv || bad "khsph-amplitude on snapshots"
worst=$(awk -F, 'NR == FNR { if (FNR > 1) a[$3] = $4; next }
                 FNR > 1 { if (!($1 in a)) { print "missing"; exit }
                           d = ($2 - a[$1]) / a[$1]; d = d < 0 ? -d : d; if (d > m) m = d }
                 END { if (m == "") m = 0; print m }' run/amplitude.csv amp.csv)
if [ "$worst" != "missing" ] && awk -v m="$worst" 'BEGIN { exit !(m < 1e-10) }'; then
    ok "extractor matches logged amplitudes (max relative difference $worst)"
else
    bad "extractor vs logged amplitudes: $worst"
fi
"$AMP" --json run/snapshots/*.h5 | grep -q '"G_e_walls"' && ok "extractor --json" || bad "extractor --json"
"$AMP" run/snapshots/*.h5 | grep -q 'linear theory' && ok "extractor table" || bad "extractor table"

# ---- CSV round trip through the dumper is exact ----
"$DUMP" csv run/snapshots/snap_000002.h5 -o a.csv &&
    "$DUMP" convert a.csv --time 0.2 -o b.h5 && "$DUMP" csv b.h5 -o b.csv
cmp -s a.csv b.csv && ok "snapshot -> CSV -> snapshot -> CSV is exact" || bad "CSV round trip"
[ -f b.xdmf ] && ok "convert writes an XDMF sidecar" || bad "convert xdmf"
"$DUMP" list run/snapshots/snap_000001.h5 | grep -q 'fields: x y vx vy density pressure mass phase id' &&
    ok "dump list shows the fields" || bad "dump list"
"$DUMP" csv --fields x,phase --time 0.1 run/snapshots/*.h5 | head -1 | grep -qx 'x,phase' &&
    ok "dump csv --fields --time" || bad "dump csv fields"
n_all=$("$DUMP" csv --fields x run/snapshots/*.h5 | wc -l)
[ "$n_all" -eq $((3 * 400 + 1)) ] && ok "dump csv of all times: 3 x 400 rows" || bad "all times $n_all"
"$DUMP" init case.ini -o init.csv && [ "$(($(wc -l < init.csv) - 1))" -eq 400 ] &&
    ok "dump init writes the 20 x 20 initial condition" || bad "dump init"
"$DUMP" init case.ini --set nx=24 -o init.h5 && "$DUMP" list init.h5 | grep -q 'particles 576' &&
    ok "dump init --set to HDF5" || bad "dump init h5"

# ---- another code's particles as CSV: amplitude of a known sine ----
awk 'BEGIN { print "x,y,phase"; n = 64; pi = atan2(0, -1)
             for (j = 0; j < n; j++) for (i = 0; i < n; i++) {
                 x = (i + 0.5) / n; y = (j + 0.5) / n
                 print x "," y "," (y < 0.5 + 0.05 * sin(2 * pi * x) ? 2 : 1) } }' > sine.csv
z=$("$AMP" --csv --time 0 sine.csv --density-ratio 2 --richardson 0 | awk -F, 'NR == 2 { print $2 }')
awk -v z="$z" 'BEGIN { exit !(z > 0.045 && z < 0.055) }' &&
    ok "CSV from another code: sine of amplitude 0.05 measures $z" || bad "CSV amplitude $z"

# ---- stop_saturated: a run stops after its growth saturates, with the same fits ----
# At nx = 20, Ri = 0.2 the amplitude passes fit_hi and twice its start, peaks and
# falls back by t* = 1.7; the full run goes to t* = 8.  The fits read only samples
# before the first one above fit_hi, so both runs must report the same bits.
fits_of() { js "$1" '[j["growth"]["rate"][k] for k in ("rate", "tstar_from", "tstar_to", "eq22")] + [f["rate"] for f in j["growth"]["fits"].values()]'; }
if "$RUN" case.ini --out sat0 --quiet --set snapshot_every=0 --set t_star_end=8 &&
   "$RUN" case.ini --out sat1 --quiet --set snapshot_every=0 --set t_star_end=8 --set stop_saturated=0.05; then
    f0=$(fits_of sat0/summary.json)
    f1=$(fits_of sat1/summary.json)
    ts1=$(js sat1/summary.json 'j["tstar"]')
    if [ -n "$f0" ] && [ "$f0" = "$f1" ] && grep -q 'saturated: 0.05 below its peak' sat1/summary.json &&
       grep -q '"status": "ok"' sat1/summary.json && [ "$(js sat1/summary.json 'j["stop"]')" = saturated ] &&
       awk -v t="$ts1" 'BEGIN { exit !(t > 0.5 && t < 4) }'; then
        ok "stop_saturated stops at t* = $ts1 of 8 with the full run's fits, bit for bit"
    else
        bad "stop_saturated: t* '$ts1', fits '$f1' against '$f0'"
    fi
else bad "khsph-run with stop_saturated"; fi
expect 2 "--set: key 'stop_saturated': stop_saturated = 1 is out of range; allowed range [0, 0.99]" \
    "stop_saturated range" "$RUN" case.ini --out x11 --set stop_saturated=1

# ---- presets: the library's scheme parameter; the case's keys win ----
# params_of SUMMARY KEY...: the run's resolved library parameters, %g, joined by '/'
params_of() { python3 -c 'import json,sys; p=json.load(open(sys.argv[1]))["parameters"]; print("/".join("%g" % p[k] for k in sys.argv[2:]))' "$@"; }
sources_of() { python3 -c 'import json,sys; p=json.load(open(sys.argv[1]))["sources"]; print("/".join(p[k] for k in sys.argv[2:]))' "$@"; }
GOVERNED="seed zeta0 alpha background_pressure background_pressure_rule hydrostatic_reference hydrostatic_compression fit_lo fit_hi fit_roughness stop_roughness"
printf 'nx = 20\nt_star_end = 0\n' > plain.ini
if "$RUN" plain.ini --print-settings > pr0.json &&
   "$RUN" plain.ini --print-settings --set scheme=paper > pr1.json &&
   "$RUN" plain.ini --print-settings --set zeta0=0.04 --set alpha=0.002 --set max_density_deviation=0.2 > pr2.json; then
    v0=$(params_of pr0.json scheme $GOVERNED) v1=$(params_of pr1.json scheme $GOVERNED)
    v2=$(params_of pr2.json zeta0 fit_lo fit_hi alpha hydrostatic_compression)
    [ "$v0" = "1/2/0.01/0/0/1/1/0.05/0.002/0.02/0.001/0.5" ] &&
        ok "default scheme growth_rate: seed flow, zeta0 0.01, alpha 0, p0 positive/0, light reference, hc 0.05, window 0.2..2 zeta0, roughness 0.001/0.5" ||
        bad "growth_rate preset values: $v0"
    [ "$v1" = "0/0/0.03/0.001/0.005/0/0/0/0/0.05/0/0" ] &&
        ok "scheme = paper: displacement, zeta0 0.03, alpha 0.001, p0 0.005 scaled, no reference, window zeta(0)..0.05" ||
        bad "paper preset values: $v1"
    [ "$v2" = "0.04/0.008/0.08/0.002/0.1" ] &&
        ok "the case's zeta0, alpha and density bound win; the window and hc follow them" ||
        bad "caller's values with growth_rate: $v2"
    [ "$(sources_of pr0.json scheme seed nx richardson)" = "default/preset/caller/derived" ] &&
        [ "$(sources_of pr2.json zeta0 fit_hi alpha)" = "caller/preset/caller" ] &&
        ok "summary sources: default, preset, caller, derived" || bad "sources: $(sources_of pr2.json zeta0 fit_hi alpha)"
    [ ! -e out ] && ok "--print-settings writes no output folder" || bad "--print-settings made out/"
else bad "khsph-run --print-settings"; fi
grep -q '"model": "cosh"' run/summary.json && ok "paper scheme reports the cosh rate" || bad "paper rate"
expect 2 "key 'scheme': scheme = 'eigen' is not one of: paper, growth_rate" "unknown scheme" \
    "$RUN" case.ini --out x0 --set scheme=eigen

# ---- scheme = growth_rate: flat start, signed sinh rate, and the roughness limit ----
# The flow seed starts flat (amplitude and roughness 0 in the first row of
# amplitude.csv).  With fit_roughness tiny the window must end at the first
# sample above it (rate.roughness_tstar), before the unlimited run's window ends.
if "$RUN" case.ini --out fl0 --quiet --set scheme=growth_rate --set t_star_end=1 --set snapshot_every=0 &&
   "$RUN" case.ini --out fl1 --quiet --set scheme=growth_rate --set t_star_end=1 --set snapshot_every=0 \
       --set fit_roughness=1e-9 &&
   "$RUN" case.ini --out fl2 --quiet --set scheme=growth_rate --set t_star_end=1 --set snapshot_every=0 \
       --set stop_roughness=1e-9; then
    [ "$(js fl0/summary.json 'j["growth"]["rate"]["model"]')" = sinh ] &&
        ok "scheme = growth_rate reports the signed sinh rate" || bad "growth_rate model"
    head -1 fl0/amplitude.csv | grep -q ',density_deviation,roughness,max_neighbours,wall_reflections,vertical_kinetic_energy$' &&
        awk -F, 'NR == 2 { exit !($4 < 1e-12 && $10 < 1e-12) }' fl0/amplitude.csv &&
        ok "flow seed: amplitude and roughness 0 at t = 0, every history column logged" ||
        bad "flow seed first row: $(sed -n 2p fl0/amplitude.csv)"
    tr=$(js fl1/summary.json 'j["growth"]["rate"]["roughness_tstar"], j["growth"]["rate"]["tstar_to"]')
    t0=$(js fl0/summary.json 'j["growth"]["rate"]["tstar_to"]')
    if python3 -c 'import sys; a, b = eval(sys.argv[1]); c = float(sys.argv[2]); sys.exit(not (a > 0 and (b is None or b < a) and a < c))' "$tr" "$t0"; then
        ok "fit_roughness ends the fit window before t* = $tr (unlimited window to $t0)"
    else bad "fit_roughness window: limit/fit end '$tr', unlimited $t0"; fi
    grep -q 'reached stop_roughness = 1e-09 dx' fl2/summary.json && [ "$(js fl2/summary.json 'j["stop"]')" = roughness ] &&
        ok "stop_roughness stops the run" || bad "stop_roughness"
else bad "khsph-run scheme = growth_rate"; fi

# ---- bad input: one message, exit 2 ----
expect 2 "cannot open case file" "missing case file" "$RUN" nosuch.ini --out x1
printf 'nx = 20\nalpah = 0.1\n' > typo.ini
expect 2 "typo.ini:2: unknown key 'alpah' (did you mean 'alpha'?)" "key typo" "$RUN" typo.ini --out x2
printf 'nx = 20\nalpha = 0.1\nnx = 20\n' > dup.ini
expect 2 "dup.ini:3: duplicate key 'nx' (first set on line 1)" "duplicate key" "$RUN" dup.ini --out x3
printf 'alpha = abc\n' > nan.ini
expect 2 "nan.ini:1: key 'alpha': alpha = 'abc' is not a number" "malformed value" "$RUN" nan.ini --out x4
printf 'alpha = 20\n' > range.ini
expect 2 "range.ini:1: key 'alpha': alpha = 20 is out of range; allowed range [0, 10]" "out of range" "$RUN" range.ini --out x5
printf '[case]\nnx = 16\n' > sect.ini
expect 2 "sect.ini:2: key 'nx' is inside section [case]" "section" "$RUN" sect.ini --out x6
printf 'nx = 20\nthis line has no equals sign\n' > garbage.ini
expect 2 "garbage.ini:2: malformed line" "malformed line" "$RUN" garbage.ini --out x7
expect 2 "--set: key 'kernel': kernel = 'cubic' is not one of: quintic, wendland2" "--set bad choice" "$RUN" case.ini --set kernel=cubic --out x8
expect 2 "--set: expected key=value" "--set without =" "$RUN" case.ini --set nx --out x9
expect 2 "expected one case file" "no case file" "$RUN"
expect 2 "richardson is derived" "derived key" bash -c "printf 'richardson = 0.3\n' > der.ini; '$RUN' der.ini --out x10"
mkdir -p folder.ini
expect 2 "folder.ini: is a folder, not a case file" "a folder as the case file" "$RUN" folder.ini --out x12
for d in x1 x2 x3 x4 x5 x6 x7 x8 x9 x10 x11 x12; do [ -e "$d" ] && bad "bad input left output folder $d"; done
ok "no output folder for rejected cases"

expect 2 "cannot read 'missing.h5'" "missing snapshot" "$AMP" missing.h5
head -c 3000 run/snapshots/snap_000001.h5 > trunc.h5
expect 2 "trunc.h5" "truncated HDF5" "$AMP" trunc.h5
echo "this is not hdf5" > junk.h5
expect 2 "'junk.h5' is not a khsph file" "not HDF5 at all" "$DUMP" list junk.h5
cp run/snapshots/snap_000001.h5 flip.h5
printf '\x55' | dd of=flip.h5 bs=1 seek=3000 conv=notrunc status=none
expect 2 "'flip.h5' is corrupt (its content does not match its checksum)" "one corrupted byte in a snapshot" "$DUMP" list flip.h5
printf 'x,y,phase\n0.1,0.2,1\n0.3,0.4\n' > trunc.csv
expect 2 "trunc.csv:3: 2 of 3 columns (truncated row?)" "truncated CSV" "$AMP" --density-ratio 2 --richardson 0 trunc.csv
printf 'x,y,phase\n0.1,abc,1\n' > word.csv
expect 2 "word.csv:2: column 'y': 'abc' is not a finite number" "non-numeric CSV field" "$AMP" --density-ratio 2 --richardson 0 word.csv
printf 'x,y,phase\n0.1,0.2,3\n' > phase.csv
expect 2 "phase must be 1 or 2" "bad phase" "$DUMP" convert phase.csv -o phase.h5
[ -e phase.h5 ] && bad "failed convert left phase.h5" || ok "failed convert leaves no output"
printf 'x,y,colour\n0.1,0.2,1\n' > col.csv
expect 2 "unknown column 'colour'" "unknown CSV column" "$DUMP" convert col.csv -o col.h5
expect 2 "density ratio and Ri are unknown" "CSV without theory inputs" "$AMP" --time 0 sine.csv
expect 2 "unknown command 'show'" "dump unknown command" "$DUMP" show a.csv
expect 2 "unknown field 'rho'" "dump unknown field" "$DUMP" csv --fields x,rho run/snapshots/snap_000000.h5
expect 2 "not a number" "non-numeric option" "$AMP" --fit-hi lots run/snapshots/snap_000000.h5

# ---- a run that blows up: exit 1, last good state and summary written ----
printf 'scheme = paper\nnx = 20\ndensity_ratio = 10\nalpha = 0\ndt = 0.02\nt_star_end = 5\n' > blow.ini
expect 1 "simulation failed" "unstable run exits 1" "$RUN" blow.ini --out blow --quiet
grep -q '"status": "unstable"' blow/summary.json && ok "summary status unstable" || bad "unstable summary"
grep -q 'particle id' blow/summary.json && ok "summary names the particle" || bad "unstable message"
last=$(ls blow/snapshots/*.h5 | tail -1)
"$DUMP" list "$last" > /dev/null && ok "last good state readable ($last)" || bad "last snapshot"

# ---- Ctrl-C: clean stop with last snapshot and summary ----
printf 'scheme = paper\nnx = 40\nt_star_end = 1000\nsnapshot_every = 1000\n' > long.ini
"$RUN" long.ini --out long --quiet & pid=$!
sleep 2
kill -INT $pid
wait $pid
rc=$?
[ $rc -eq 130 ] && ok "SIGINT exits 130" || bad "SIGINT exit $rc"
grep -q '"status": "interrupted"' long/summary.json && ok "summary status interrupted" || bad "interrupted summary"
[ "$(ls long/snapshots/*.h5 | wc -l)" -eq 2 ] && ok "first and last state snapshotted" || bad "interrupted snapshots"

# ---- SIGKILL mid-run, then --restart: nothing lost, bit for bit ----
printf 'nx = 40\nri_carrier = split\nrichardson = 0.3\nt_star_end = 0.3\nsnapshot_every = 0.05\nstop_roughness = 0\n' > k.ini
"$RUN" k.ini --out full --quiet || bad "uninterrupted run"
"$RUN" k.ini --out part --quiet & pid=$!
for i in $(seq 1 200); do
    sleep 0.1
    [ "$(ls part/snapshots 2>/dev/null | grep -c 'h5$')" -ge 3 ] && break
done
kill -9 $pid
wait $pid 2>/dev/null
n_before=$(ls part/snapshots | grep -c 'h5$')
torn=0
for f in part/snapshots/*.h5 part/checkpoint.h5; do "$DUMP" list "$f" > /dev/null 2>&1 || torn=1; done
[ $torn -eq 0 ] && ok "after SIGKILL every snapshot and the checkpoint are readable ($n_before snapshots)" ||
    bad "a torn file after SIGKILL"
if "$RUN" k.ini --out part --restart part/checkpoint.h5 --quiet; then ok "--restart exits 0"; else bad "--restart"; fi
"$DUMP" csv "$(ls full/snapshots/*.h5 | tail -1)" -o f_last.csv
"$DUMP" csv "$(ls part/snapshots/*.h5 | tail -1)" -o p_last.csv
cmp -s f_last.csv p_last.csv && ok "killed + restarted run ends bit for bit as the uninterrupted one" ||
    bad "restart not bitwise"
cmp -s full/amplitude.csv part/amplitude.csv && ok "amplitude.csv identical after restart" ||
    bad "amplitude.csv differs after restart"
expect 2 "--restart: cannot read 'nope.h5'" "restart from a missing file" "$RUN" k.ini --out part --restart nope.h5
expect 2 "not a checkpoint" "restart from a plain snapshot" "$RUN" k.ini --out part --restart part/snapshots/snap_000001.h5

# ---- a full disk (simulated by a file-size limit): a message, exit 2, no crash ----
printf 'nx = 40\nt_star_end = 0.05\n' > fd.ini
expect 2 "File too large" "output past a file-size limit" bash -c "ulimit -f 64; '$RUN' fd.ini --out fd --quiet"
grep -q '"status": "output_failed"' fd/summary.json && ok "summary says output_failed" || bad "full-disk summary"
[ -z "$(ls fd/snapshots)" ] && ok "no temporary or torn snapshot left" || bad "left: $(ls fd/snapshots)"

# ---- a read-only destination (/sys refuses new files even to root) ----
if [ -d /sys ] && ! touch /sys/khsph_probe 2>/dev/null; then
    expect 2 "cannot create folder '/sys/khsph_out'" "run into a read-only place" "$RUN" case.ini --out /sys/khsph_out --quiet
    expect 2 "cannot create '/sys/init.h5" "snapshot into a read-only place" "$DUMP" init case.ini -o /sys/init.h5
    expect 2 "cannot create '/sys/a.csv" "CSV into a read-only place" "$DUMP" csv run/snapshots/snap_000001.h5 -o /sys/a.csv
fi

# ---- inputs that crashed the fuzzers once: refused cleanly now ----
for f in "$CASES"/../../fuzz/regressions/snap/*; do
    [ -f "$f" ] || continue
    cp "$f" "regression_$(basename "$f").h5"
    expect 2 "is not a khsph file" "fuzz regression $(basename "$f")" "$DUMP" list "regression_$(basename "$f").h5"
done

# ---- every example case file is valid ----
for f in "$CASES"/*.ini; do
    "$DUMP" init "$f" --set nx=20 -o "case_$(basename "$f" .ini).csv" &&
        ok "example case $(basename "$f") loads" || bad "example case $f"
done

# ---- --help lists the options and exits 0 ----
"$RUN" --help | grep -q -- '--set KEY=VALUE' && ok "khsph-run --help" || bad "run help"
"$RUN" --help | grep -q 'background_pressure' && ok "khsph-run --help lists parameters" || bad "run help params"
"$AMP" --help | grep -q -- '--fit-hi' && ok "khsph-amplitude --help" || bad "amp help"
"$DUMP" --help | grep -q 'convert IN.csv' && ok "khsph-dump --help" || bad "dump help"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
