#!/usr/bin/env bash
# CLI test of pcc_lab, run by CTest:
#   bash test/test_cli.sh <path-to-pcc_lab-binary> <repo-source-dir>
# Prints one "ok - ..." / "FAIL - ..." line per check and ends with "N passed, M failed";
# exits 0 only when nothing failed. Simulation runs use a small sample (~750 disks, ~2 s each).
set -u

BIN=${1:?usage: test_cli.sh <pcc_lab binary> <repo source dir>}
SRC=${2:?usage: test_cli.sh <pcc_lab binary> <repo source dir>}
PY=/usr/bin/python3   # system python: has json, yaml and h5py (a pyenv python3 may not)

tmp=$(mktemp -d "${TMPDIR:-/tmp}/pcc_lab_cli.XXXXXX") || { echo "FAIL - mktemp"; echo "0 passed, 1 failed"; exit 1; }
trap 'rm -rf "$tmp"' EXIT

pass=0
fail=0
ok()   { echo "ok - $*";   pass=$((pass + 1)); }
bad()  { echo "FAIL - $*"; fail=$((fail + 1)); }
# check "description" command...   : ok when the command succeeds
check() { local d=$1; shift; if "$@" >/dev/null 2>&1; then ok "$d"; else bad "$d"; fi; }

# Small sample: seconds per run. --threads 1 keeps runs cheap when CTest runs tests in parallel.
SMALL=(--set sample.width=0.02 --set sample.height=0.04 --set sample.rmin=0.4e-3 --set test.axial_strain_rate=5 --threads 1)
QUIET=(--quiet)

# run NAME args... : stdout -> $tmp/NAME.out, stderr -> $tmp/NAME.err, exit code -> $tmp/NAME.rc
run() {
    local name=$1; shift
    "$BIN" "$@" >"$tmp/$name.out" 2>"$tmp/$name.err"
    echo $? >"$tmp/$name.rc"
}
rc_of() { cat "$tmp/$1.rc"; }
rc_is() { [ "$(rc_of "$1")" = "$2" ]; }

# ---------------------------------------------------------------- python helpers
cat >"$tmp/jsonq.py" <<'EOF'
# jsonq.py FILE [EXPR]: the last non-empty line of FILE must be a JSON object (bound to d);
# EXPR (a python expression) must then be true. Exit 0 on success, 1 otherwise.
import json, sys
try:
    lines = [l for l in open(sys.argv[1]).read().splitlines() if l.strip()]
    d = json.loads(lines[-1])
    assert isinstance(d, dict)
except Exception as e:
    print("no JSON object on the last line:", e, file=sys.stderr)
    sys.exit(1)
expr = sys.argv[2] if len(sys.argv) > 2 else "True"
ok = eval(expr, {"d": d, "math": __import__("math")})
if not ok:
    print("false:", expr, "with", d, file=sys.stderr)
sys.exit(0 if ok else 1)
EOF
cat >"$tmp/nojson.py" <<'EOF'
# nojson.py FILE: exit 0 when no line of FILE parses as a JSON object.
import json, sys
for l in open(sys.argv[1]).read().splitlines():
    try:
        if isinstance(json.loads(l), dict):
            sys.exit(1)
    except Exception:
        pass
sys.exit(0)
EOF
jq()      { "$PY" "$tmp/jsonq.py" "$@"; }
no_json() { "$PY" "$tmp/nojson.py" "$tmp/$1.out"; }
# jval FILE KEY: repr() of KEY in the last-line JSON of FILE, or "none"
jval() {
    "$PY" -c 'import json, sys
d = json.loads([l for l in open(sys.argv[1]).read().splitlines() if l.strip()][-1])
print(repr(d[sys.argv[2]]))' "$1" "$2" 2>/dev/null || echo none
}

# ================================================================ 1. --help, --version
run help --help
check "--help exits 0" rc_is help 0
for w in biaxial genesis bench; do
    check "--help mentions $w" grep -q "$w" "$tmp/help.out"
done
run version --version
check "--version exits 0" rc_is version 0
check "--version prints a version number" grep -Eq '[0-9]+\.[0-9]+\.[0-9]+' "$tmp/version.out"
pkg_version=$(sed -n 's:.*<version>\(.*\)</version>.*:\1:p' "$SRC/package.xml" 2>/dev/null | head -n1)
check "package.xml has a <version>" test -n "$pkg_version"
check "--version matches package.xml ($pkg_version)" grep -qF "${pkg_version:-no-version}" "$tmp/version.out"

# ================================================================ 2. keys
run keys keys
check "keys exits 0" rc_is keys 0
cat >"$tmp/keys.py" <<'EOF'
# every key of config/default.yaml is listed by `pcc_lab keys`, with a unit column
import sys, yaml
def flat(d, p=""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from flat(v, p + k + ".")
        else:
            yield p + k
want = set(flat(yaml.safe_load(open(sys.argv[1]))))
rows = {}
for l in open(sys.argv[2]):
    f = l.split()
    if len(f) >= 3:
        rows[f[0]] = f[1]
missing = sorted(want - set(rows))
if missing:
    print("missing keys:", missing, file=sys.stderr); sys.exit(1)
if len(want) < 10:
    print("default.yaml has too few keys", file=sys.stderr); sys.exit(1)
expect = {"sample.rmin": "m", "material.bond_modulus": "Pa", "test.confining_stress": "Pa",
          "sample.density": "kg/m^3", "seed": "-"}
for k, u in expect.items():
    if rows.get(k) != u:
        print(k, "unit", rows.get(k), "!=", u, file=sys.stderr); sys.exit(1)
EOF
check "keys lists every key of config/default.yaml" "$PY" "$tmp/keys.py" "$SRC/config/default.yaml" "$tmp/keys.out"
for k in sample.rmin material.bond_modulus test.confining_stress; do
    check "keys lists $k with its unit" grep -Eq "^$k[[:space:]]+(m|Pa)[[:space:]]" "$tmp/keys.out"
done

# ================================================================ 3. bad input -> exit 2, named field
printf 'sample: [unclosed\n  width: 0.02\n' >"$tmp/malformed.yaml"
printf 'sample:\n  widht: 1\n' >"$tmp/unknown.yaml"
missing_cfg="$tmp/no_such_dir/missing_config.yaml"
# bad_input NAME "needle in stderr" args...
bad_input() {
    local name=$1 needle=$2; shift 2
    run "$name" "$@"
    if rc_is "$name" 2 && grep -qF -- "$needle" "$tmp/$name.err" && no_json "$name"; then
        ok "bad input ($name): exit 2, stderr names '$needle', no JSON"
    else
        bad "bad input ($name): exit $(rc_of "$name") (want 2), stderr: $(head -c 300 "$tmp/$name.err")"
    fi
}
bad_input unknown_key      sample.widht          biaxial "${SMALL[@]}" "${QUIET[@]}" --set sample.widht=0.05
bad_input negative_rmin    sample.rmin           biaxial "${SMALL[@]}" "${QUIET[@]}" --set sample.rmin=-1e-3
bad_input ratio_below_1    sample.radius_ratio   biaxial "${SMALL[@]}" "${QUIET[@]}" --set sample.radius_ratio=0.9
bad_input malformed_yaml   malformed             biaxial "${SMALL[@]}" "${QUIET[@]}" --config "$tmp/malformed.yaml"
bad_input yaml_unknown_key sample.widht          biaxial "${SMALL[@]}" "${QUIET[@]}" --config "$tmp/unknown.yaml"
bad_input non_numeric      test.confining_stress biaxial "${SMALL[@]}" "${QUIET[@]}" --set test.confining_stress=abc
bad_input unknown_command  frobnicate            frobnicate
bad_input unknown_option   --frobnicate          biaxial "${SMALL[@]}" "${QUIET[@]}" --frobnicate
bad_input missing_config   "$missing_cfg"        biaxial "${SMALL[@]}" "${QUIET[@]}" --config "$missing_cfg"
bad_input set_without_eq   sample.rmin           biaxial "${SMALL[@]}" "${QUIET[@]}" --set sample.rmin
printf 'sample:\n  width: 0.02\n  width: 0.03\n' >"$tmp/dup.yaml"
bad_input duplicate_key    "given twice"         biaxial "${SMALL[@]}" "${QUIET[@]}" --config "$tmp/dup.yaml"
bad_input empty_solution   --solution            biaxial "${SMALL[@]}" "${QUIET[@]}" --solution ""
bad_input hex_layout       two_flaw_beta0x2d     biaxial "${SMALL[@]}" "${QUIET[@]}" --flaws two_flaw_beta0x2d
bad_input exp_layout       two_flaw_beta1e1      biaxial "${SMALL[@]}" "${QUIET[@]}" --flaws two_flaw_beta1e1
# per-command options (CLI11): help per command, an option a command does not take is an error, --opt=value
run help_biaxial biaxial --help
check "biaxial --help: exit 0, lists its options" bash -c "[ \"\$(cat '$tmp/help_biaxial.rc')\" = 0 ] && grep -q -- '--flaws' '$tmp/help_biaxial.out' && grep -q -- '--checkpoint-every' '$tmp/help_biaxial.out'"
check "damage --help does not list biaxial's --flaws" bash -c "'$BIN' damage --help | grep -q -- '--solution' && ! '$BIN' damage --help | grep -q -- '--flaws'"
bad_input option_elsewhere --workers          damage --workers 7 --tip-distance 3
bad_input positional_extra "not expected"     biaxial "${SMALL[@]}" "${QUIET[@]}" extra_word
run seed_eq config "${SMALL[@]}" --seed=3 --set=sample.width=0.03
check "--seed=3 and --set=key=value are accepted" bash -c "[ \"\$(cat '$tmp/seed_eq.rc')\" = 0 ] && grep -q '^seed: 3' '$tmp/seed_eq.out' && grep -q 'width: 0.03 ' '$tmp/seed_eq.out'"
# pcc_lab check: the inputs of a test, nothing run (the load frame's check before genesis)
bad_input check_solution "unknown solution"     check --solution acid --days 3
bad_input check_days     corrosion.days         check --solution pH3 --days -5
bad_input check_layout   two_flaw_beta4x        check --flaws two_flaw_beta4x
run check_ok check --solution pH3 --days 60 --flaws two_flaw_beta45
check "check with good inputs: exit 0, JSON ok" jq "$tmp/check_ok.out" "d['ok'] is True and d['flaws'] == 'two_flaw_beta45'"
# plausible nonsense refused before the run, naming the key and the limit
bad_input skin_tiny      simulation.skin          biaxial "${SMALL[@]}" "${QUIET[@]}" --set simulation.skin=1e-9
bad_input rate_absurd    "not quasi-static"       biaxial "${SMALL[@]}" "${QUIET[@]}" --set test.axial_strain_rate=1e12
bad_input rate_dynamic   "not quasi-static"       biaxial "${SMALL[@]}" "${QUIET[@]}" --set test.axial_strain_rate=1e4
bad_input rate_200       "above 96.7943 /s"       biaxial "${SMALL[@]}" "${QUIET[@]}" --set test.axial_strain_rate=200
bad_input sample_tall    sample.height            biaxial "${SMALL[@]}" "${QUIET[@]}" --set sample.height=1e3
bad_input record_every   test.record_strain_interval biaxial "${SMALL[@]}" "${QUIET[@]}" --set test.record_strain_interval=1
bad_input strain_tiny    test.max_axial_strain    biaxial "${SMALL[@]}" "${QUIET[@]}" --set test.max_axial_strain=1e-9
bad_input confine_absurd test.confining_stress    biaxial "${SMALL[@]}" "${QUIET[@]}" --set test.confining_stress=1e12
bad_input iso_absurd     genesis.isotropic_stress biaxial "${SMALL[@]}" "${QUIET[@]}" --set genesis.isotropic_stress=1e12
bad_input lambda_absurd  material.bond_radius_multiplier biaxial "${SMALL[@]}" "${QUIET[@]}" --set material.bond_radius_multiplier=100
# a run whose cost is out of all proportion: refused before it starts, with both numbers (--force lifts it)
bad_input rate_tiny      simulation.max_cycles    biaxial "${SMALL[@]}" "${QUIET[@]}" --set test.axial_strain_rate=1e-9
bad_input density_tiny   simulation.max_cycles    biaxial "${SMALL[@]}" "${QUIET[@]}" --set sample.density=1e-30
bad_input sample_huge    simulation.max_memory    biaxial "${SMALL[@]}" "${QUIET[@]}" --set sample.rmin=1e-6
bad_input genesis_huge   simulation.max_memory    genesis "${SMALL[@]}" "${QUIET[@]}" --set sample.width=1000 --out "$tmp/never.h5"
# integer flags: no silent wrap or ignore
bad_input threads_negative --threads          biaxial "${SMALL[@]}" "${QUIET[@]}" --threads -7
bad_input threads_wrap     --threads          biaxial "${SMALL[@]}" "${QUIET[@]}" --threads 4294967297
bad_input seeds_wrap       --seeds            calibrate --seeds 4294967297
bad_input workers_zero     --workers          campaign --matrix table7 --out "$tmp/never" --workers 0
bad_input base_measured    --base-measured       calibrate "${SMALL[@]}" --base-measured 230,55
bad_input calib_workers    --workers             calibrate "${SMALL[@]}" --workers 0

# an inverse analysis whose target no D_p reaches: marked in the JSON, exit 4 (not 0 with D_p = 0)
printf 'solution,days,peak_mpa\npH3,20,5000\n' >"$tmp/unreachable.csv"
run inverse_unreachable inverse "${SMALL[@]}" "${QUIET[@]}" --seeds 1 --targets "$tmp/unreachable.csv"
check "inverse with an unreachable target: exit 4" rc_is inverse_unreachable 4
check "inverse with an unreachable target: JSON says converged false" jq "$tmp/inverse_unreachable.out" "d['converged'] is False and d['targets'][0]['converged'] is False"

# ================================================================ 4. numerical blow-up -> exit 3
run blowup biaxial "${SMALL[@]}" "${QUIET[@]}" --set simulation.timestep=1e-5
check "blow-up (timestep 1e-5 s): exit 3" rc_is blowup 3
check "blow-up: stderr says blow-up" grep -qi "blow-up" "$tmp/blowup.err"
check "blow-up: no JSON on stdout" no_json blowup
# a sample that cannot be made is an error (exit 3, a word of the reason, no JSON), never "particles: 0"
genesis_fails() {
    local name=$1 needle=$2; shift 2
    run "$name" biaxial "${SMALL[@]}" "${QUIET[@]}" "$@"
    if rc_is "$name" 3 && grep -qiF -- "$needle" "$tmp/$name.err" && no_json "$name"; then
        ok "no sample ($name): exit 3, stderr says '$needle', no JSON"
    else
        bad "no sample ($name): exit $(rc_of "$name") (want 3), stderr: $(head -c 300 "$tmp/$name.err")"
    fi
}
genesis_fails ratio_10       "largest particles across" --set sample.radius_ratio=10
genesis_fails no_damping     "did not converge"      --set simulation.damping=0
genesis_fails min_contacts   "radius ratio"          --set genesis.min_contacts=100
genesis_fails soft_shear     "did not converge"      --set material.stiffness_ratio=1e-6
genesis_fails stiff_contacts "did not converge"      --set material.contact_modulus=1e20
genesis_fails tiny_timestep  "did not converge"      --set simulation.timestep=1e-15
# a phase out of its step limit fails the test with the reason (exit 3), never loads an unconfined sample
genesis_fails confine_short  "confinement not reached" --set test.confine_max_steps=10
# more plausible nonsense refused before the run (exit 2, the key named)
bad_input soft_contacts  "not quasi-static"       biaxial "${SMALL[@]}" "${QUIET[@]}" --set material.contact_modulus=1e-3
bad_input heavy_grains   "not quasi-static"       biaxial "${SMALL[@]}" "${QUIET[@]}" --set sample.density=1e30
bad_input skin_huge      simulation.skin          biaxial "${SMALL[@]}" "${QUIET[@]}" --set simulation.skin=100
bad_input bond_gap_zero  genesis.bond_gap         biaxial "${SMALL[@]}" "${QUIET[@]}" --set genesis.bond_gap=0
# legal but not quite quasi-static (50 /s on the small sample: the peak is 9 % high): runs, warned in the JSON
run rate_50 biaxial "${SMALL[@]}" "${QUIET[@]}" --set test.axial_strain_rate=50 --set test.max_axial_strain=0.004
check "rate 50 /s: exit 0" rc_is rate_50 0
check "rate 50 /s: JSON warnings say not quasi-static" \
    jq "$tmp/rate_50.out" "any('not quasi-static' in w for w in d['warnings'])"
# far more threads than cores: capped with a warning, the run goes on
run threads_1000 biaxial "${SMALL[@]}" "${QUIET[@]}" --threads 1000 --set test.max_axial_strain=0.001
check "--threads 1000: exit 0 with a warning that it is capped" \
    bash -c "[ \"\$(cat '$tmp/threads_1000.rc')\" = 0 ] && grep -q 'threads on' '$tmp/threads_1000.err'"

# ================================================================ 5. biaxial run
run a biaxial "${SMALL[@]}" "${QUIET[@]}" --seed 3 --out "$tmp/a.h5"
check "biaxial --seed 3 --out a.h5: exit 0" rc_is a 0
check "biaxial at the small sample's 5 /s: no warning" jq "$tmp/a.out" "d['warnings'] == []"
KEYS='["particles","bonds","steps","seed","peak_axial_stress_mpa","peak_deviatoric_stress_mpa","youngs_modulus_gpa","poisson_ratio","crack_initiation_stress_mpa","tensile_cracks","shear_cracks","wall_seconds"]'
check "biaxial: last stdout line is JSON with all summary keys" jq "$tmp/a.out" "all(k in d for k in $KEYS)"
check "biaxial: seed == 3" jq "$tmp/a.out" "d['seed'] == 3"
check "biaxial: peak_axial_stress_mpa > 0" jq "$tmp/a.out" "d['peak_axial_stress_mpa'] > 0"
check "biaxial: particles > 0, bonds > 0, steps > 0" jq "$tmp/a.out" "d['particles'] > 0 and d['bonds'] > 0 and d['steps'] > 0"
check "biaxial: --out file written" test -s "$tmp/a.h5"
check "biaxial --out: provenance attributes git_commit, created_utc, command_line, host" "$PY" -c "
import h5py, sys
a = h5py.File(sys.argv[1], 'r').attrs
sys.exit(0 if a['git_commit'] and a['created_utc'].endswith('Z') and '--seed 3' in a['command_line'] and a['host'] else 1)" "$tmp/a.h5"
check "biaxial --quiet: no progress line on stderr" bash -c "! grep -q '^\[pcc_lab\]' '$tmp/a.err'"

run progress biaxial "${SMALL[@]}" --seed 3 --set output.progress_seconds=0.01 --set test.max_axial_strain=0.001
check "biaxial without --quiet: exit 0" rc_is progress 0
check "biaxial without --quiet: progress line '[pcc_lab] ...' on stderr" grep -q '^\[pcc_lab\]' "$tmp/progress.err"
check "biaxial progress lines carry the elapsed time" grep -q 'elapsed [0-9]* s' "$tmp/progress.err"
check "biaxial without --quiet: stdout still ends with JSON" jq "$tmp/progress.out"

# ================================================================ 6. determinism
run a2 biaxial "${SMALL[@]}" "${QUIET[@]}" --seed 3 --out "$tmp/a2.h5"
run s4 biaxial "${SMALL[@]}" "${QUIET[@]}" --seed 4
cat >"$tmp/same.py" <<'EOF'
import json, sys
def last(p):
    return json.loads([l for l in open(p).read().splitlines() if l.strip()][-1])
a, b = last(sys.argv[1]), last(sys.argv[2])
for d in (a, b):
    for k in ("wall_seconds", "result_file"):
        d.pop(k, None)
if a != b:
    print({k: (a.get(k), b.get(k)) for k in set(a) | set(b) if a.get(k) != b.get(k)}, file=sys.stderr)
sys.exit(0 if a == b else 1)
EOF
check "determinism: second --seed 3 run exits 0" rc_is a2 0
check "determinism: same seed gives identical JSON (except wall_seconds, result_file)" \
    "$PY" "$tmp/same.py" "$tmp/a.out" "$tmp/a2.out"
check "determinism: --seed 4 run exits 0 with seed 4" jq "$tmp/s4.out" "d['seed'] == 4"
peak3=$(jval "$tmp/a.out" peak_axial_stress_mpa)
check "determinism: --seed 4 gives a different peak_axial_stress_mpa" jq "$tmp/s4.out" "repr(d['peak_axial_stress_mpa']) != '$peak3' and '$peak3' != 'none'"

# ================================================================ 7. HDF5 result
cat >"$tmp/h5check.py" <<'EOF'
import json, sys, h5py
f = h5py.File(sys.argv[1], "r")
d = json.loads([l for l in open(sys.argv[2]).read().splitlines() if l.strip()][-1])
what = sys.argv[3]
def s(v):
    return v.decode() if isinstance(v, bytes) else str(v)
if what == "root":
    for a in ("config", "seed", "version", "program"):
        assert a in f.attrs, "missing root attribute " + a
    assert int(f.attrs["seed"]) == 3, f.attrs["seed"]
    assert s(f.attrs["program"]) == "pcc_lab", f.attrs["program"]
    assert "version" in d, "the JSON has no version"
    assert s(f.attrs["version"]) == d["version"], (f.attrs["version"], d["version"])
    assert "seed: 3" in s(f.attrs["config"]), "config attribute does not hold the effective seed"
elif what == "datasets":
    for p in ("/stress_strain/axial_stress", "/cracks/mode", "/particles/x", "/bonds/sigma_c"):
        assert isinstance(f.get(p), h5py.Dataset), "missing dataset " + p
    assert s(f["/stress_strain/axial_stress"].attrs.get("units")) == "Pa", "axial_stress units"
    assert f["/particles/x"].shape[0] == d["particles"], "particles/x length"
    assert f["/bonds/sigma_c"].shape[0] == d["bonds"], "bonds/sigma_c length"
    assert f["/cracks/mode"].shape[0] == d["tensile_cracks"] + d["shear_cracks"], "cracks/mode length"
    assert f["/stress_strain/axial_stress"].shape[0] > 1, "stress_strain empty"
elif what == "summary":
    p = float(f["/summary"].attrs["peak_axial_stress_mpa"])
    assert p == d["peak_axial_stress_mpa"], (p, d["peak_axial_stress_mpa"])
EOF
for w in root datasets summary; do
    case $w in
        root)     desc="HDF5: root attributes config, seed (== 3), version, program" ;;
        datasets) desc="HDF5: /stress_strain/axial_stress (units Pa), /cracks/mode, /particles/x, /bonds/sigma_c" ;;
        summary)  desc="HDF5: /summary peak_axial_stress_mpa equals the JSON's" ;;
    esac
    check "$desc" "$PY" "$tmp/h5check.py" "$tmp/a.h5" "$tmp/a.out" "$w"
done

# ================================================================ 8. genesis + --sample
run gen genesis --out "$tmp/s.h5" "${SMALL[@]}" "${QUIET[@]}" --seed 3
check "genesis --out s.h5: exit 0" rc_is gen 0
check "genesis: JSON with particles > 0 and bonds > 0" jq "$tmp/gen.out" "d['particles'] > 0 and d['bonds'] > 0"
check "genesis: sample file written" test -s "$tmp/s.h5"
nparticles=$(jval "$tmp/gen.out" particles)
run fromsample biaxial --sample "$tmp/s.h5" "${SMALL[@]}" "${QUIET[@]}" --seed 3
check "biaxial --sample s.h5: exit 0" rc_is fromsample 0
check "biaxial --sample s.h5: same particles count as genesis ($nparticles)" jq "$tmp/fromsample.out" "repr(d['particles']) == '$nparticles'"
run gen_noout genesis "${SMALL[@]}" "${QUIET[@]}" --seed 3
check "genesis without --out: exit 2" rc_is gen_noout 2
check "genesis without --out: no JSON on stdout" no_json gen_noout
run missing_sample biaxial --sample "$tmp/no_such_sample.h5" "${SMALL[@]}" "${QUIET[@]}"
if rc_is missing_sample 2 && grep -qF "no_such_sample.h5" "$tmp/missing_sample.err" && no_json missing_sample; then
    ok "biaxial --sample missing file: exit 2, stderr names the path"
else
    bad "biaxial --sample missing file: exit $(rc_of missing_sample) (want 2), stderr: $(head -c 300 "$tmp/missing_sample.err")"
fi

# ================================================================ 9. config
run cfg config --set test.confining_stress=5e6
check "config --set test.confining_stress=5e6: exit 0" rc_is cfg 0
check "config prints confining_stress: 5.0e+06" grep -Eq 'confining_stress: (5(\.0)?e\+0?6|5000000)([[:space:]]|$)' "$tmp/cfg.out"
# note: numbers are written with a mantissa dot (5.0e+06) so that YAML 1.1 readers see a number
check "config output is parseable YAML with test.confining_stress == 5e6" \
    "$PY" -c 'import sys, yaml; d = yaml.safe_load(open(sys.argv[1])); assert float(d["test"]["confining_stress"]) == 5e6' "$tmp/cfg.out"

# ================================================================ 9b. cracks: re-analysis of a stored flawed result
run fl biaxial "${SMALL[@]}" "${QUIET[@]}" --seed 2 --flaws two_flaw_beta45 --out "$tmp/fl.h5"
check "biaxial --flaws two_flaw_beta45 --out fl.h5: exit 0" rc_is fl 0
check "biaxial --flaws: JSON has 4 tips and the coalescence keys" \
    jq "$tmp/fl.out" "len(d['tips']) == 4 and all(k in d for k in ['coalescence','coalescence_stage','flaws_linked','bridge_cracks','early_crack_tips'])"
run cr cracks --result "$tmp/fl.h5"
check "cracks --result fl.h5: exit 0" rc_is cr 0
cat >"$tmp/same.py" <<'EOF'
import json, sys
a = json.loads([l for l in open(sys.argv[1]) if l.strip()][-1])
b = json.loads([l for l in open(sys.argv[2]) if l.strip()][-1])
keys = ["n1", "first_crack_mode", "early_crack_tips", "tips", "tips_first_tensile", "bridge_cracks", "coalescence",
        "coalescence_stress_mpa", "coalescence_stage", "flaws_linked", "crack_clusters", "largest_cluster", "stages",
        "peak_axial_stress_mpa", "crack_initiation_stress_mpa"]
diff = [k for k in keys if a.get(k) != b.get(k)]
print("differ:", diff, file=sys.stderr)
sys.exit(1 if diff else 0)
EOF
check "cracks: the re-analysis equals the run's own crack analysis" "$PY" "$tmp/same.py" "$tmp/fl.out" "$tmp/cr.out"
run cr_wide cracks --result "$tmp/fl.h5" --tip-distance 0.02 --touch-distance 0.004
check "cracks --tip-distance 0.02 --touch-distance 0.004: every tip has a first crack, the bridge coalesces" \
    jq "$tmp/cr_wide.out" "all(t['first_mode'] != 'none' for t in d['tips']) and d['coalescence'] and d['tip_distance'] == 0.02"
bad_input cracks_noresult  --result        cracks
bad_input cracks_missing   no_such.h5      cracks --result "$tmp/no_such.h5"
bad_input cracks_sample    stress_strain   cracks --result "$tmp/s.h5"
bad_input cracks_negative  distances       cracks --result "$tmp/fl.h5" --touch-distance -1
bad_input cracks_nan       --tip-distance  cracks --result "$tmp/fl.h5" --tip-distance abc

# ================================================================ 9b. issue-9 keys: genesis record, confinement, residual, damage warnings
check "biaxial: genesis object with its quality keys, converged" jq "$tmp/a.out" \
    "all(k in d['genesis'] for k in ['particles','radius_min_m','radius_max_m','radius_ratio','porosity','coordination','bonds_per_particle','locked_in_bond_stress_ratio','isotropic_stress_error','converged','steps']) and d['genesis']['converged']"
check "biaxial: genesis radius_ratio <= sample.radius_ratio (1.66)" jq "$tmp/a.out" "d['genesis']['radius_ratio'] <= 1.66 * (1 + 1e-12)"
check "biaxial: confinement_error_max_mpa < 2 % of 10 MPa, residual_stress_mpa and axial_strain_at_stop after the peak" jq "$tmp/a.out" \
    "d['confinement_error_max_mpa'] < 0.2 and d['residual_stress_mpa'] < d['peak_axial_stress_mpa'] and d['axial_strain_at_stop'] > d['axial_strain_at_peak']"
check "genesis: JSON genesis object = the sample's record" jq "$tmp/gen.out" "d['genesis']['particles'] == d['particles'] and d['genesis']['converged']"
run dmg_vertex damage --solution pH5 --days 60
check "damage pH5 60 d: D_p 0.2791 held at the vertex, with a warning naming it" jq "$tmp/dmg_vertex.out" \
    "abs(d['damage_at_days'] - 0.2791) < 1e-4 and len(d['warnings']) == 1 and 'vertex' in d['warnings'][0]"
run dmg_ok damage --solution pH3 --days 40
check "damage pH3 40 d: no warning" jq "$tmp/dmg_ok.out" "d['warnings'] == []"
run dmg_far damage --solution pH7 --days 62
check "damage pH7 62 d: a warning (beyond the 60-day data, before the 64.1 d vertex)" jq "$tmp/dmg_far.out" "len(d['warnings']) == 1 and '60-day' in d['warnings'][0]"
run oldkey config --set test.stop_peak_fraction=0.7
check "config: the old key test.stop_peak_fraction sets test.stop_at_fraction_of_peak" grep -q "stop_at_fraction_of_peak: 0.7" "$tmp/oldkey.out"

# ================================================================ 9b2. provenance of reused samples
run prov_gen genesis "${SMALL[@]}" "${QUIET[@]}" --seed 7 --out "$tmp/s7.h5"
run prov_cor corrode --sample "$tmp/s7.h5" --solution pH5 --days 40 "${SMALL[@]}" "${QUIET[@]}" --out "$tmp/s7c.h5"
check "corrode --sample (seed 7): the corroded sample keeps seed 7" jq "$tmp/prov_cor.out" "d['seed'] == 7 and d['solution'] == 'pH5'"
run prov_bx biaxial --sample "$tmp/s7c.h5" "${SMALL[@]}" "${QUIET[@]}"
check "biaxial --sample of a corroded sample reports its seed and treatment (7, pH5, 40 d, D_p)" jq "$tmp/prov_bx.out" \
    "d['seed'] == 7 and d['solution'] == 'pH5' and d['days'] == 40 and abs(d['bond_damage'] - $(jval "$tmp/prov_cor.out" bond_damage)) < 1e-12"
# a loaded sample keeps its own seed and geometry (issue 30: --seed and --set sample.* were silently ignored)
bad_input sample_seed  "was made with seed 7, not 8" biaxial --sample "$tmp/s7.h5" "${SMALL[@]}" "${QUIET[@]}" --seed 8
bad_input sample_rmin  "sample.rmin"                 corrode --sample "$tmp/s7.h5" "${SMALL[@]}" --set sample.rmin=0.5e-3 --solution pH3 --days 1 --out "$tmp/x.h5"
run sample_same biaxial --sample "$tmp/s7.h5" "${SMALL[@]}" "${QUIET[@]}" --seed 7 --set sample.rmin=0.0004
check "--sample with the sample's own seed and geometry repeated: accepted" rc_is sample_same 0
bad_input prov_twice  "already corroded" corrode --sample "$tmp/s7c.h5" --solution pH3 --days 10 --out "$tmp/x.h5"
bad_input prov_twice2 "already corroded" biaxial --sample "$tmp/s7c.h5" --solution pH3 --days 10 "${SMALL[@]}" "${QUIET[@]}"

# ================================================================ 9c. checkpoint: killed and resumed = never interrupted
# a slower platen (more cycles) so that the kill lands mid-test on a fast machine too
CK=("${SMALL[@]}" --seed 2 --solution pH3 --days 40 --set test.axial_strain_rate=1)
run ck_ref biaxial "${CK[@]}" "${QUIET[@]}" --out "$tmp/ck_ref.h5"
"$BIN" biaxial "${CK[@]}" "${QUIET[@]}" --checkpoint "$tmp/ck.h5" --checkpoint-every 3000 --out "$tmp/ck_killed.h5" \
    >"$tmp/ck_killed.out" 2>"$tmp/ck_killed.err" &
ck_pid=$!
for _ in $(seq 1 600); do [ -f "$tmp/ck.h5" ] && break; sleep 0.1; done
sleep 0.5   # a few more checkpoints, then SIGKILL mid-test
kill -9 "$ck_pid" 2>/dev/null
wait "$ck_pid" 2>/dev/null
check "checkpoint: written before the kill" test -s "$tmp/ck.h5"
check "checkpoint: the killed run wrote no result" test ! -e "$tmp/ck_killed.h5"
run ck_resume biaxial --resume "$tmp/ck.h5" --threads 2 "${QUIET[@]}" --out "$tmp/ck_resumed.h5"
check "resume: exit 0" rc_is ck_resume 0
cat >"$tmp/same_run.py" <<'EOF'
# same_run.py A.json B.json A.h5 B.h5: the JSON (minus wall time, threads, file name) and every dataset equal
import json, sys, h5py, numpy as np
def last(p): return json.loads([l for l in open(p).read().splitlines() if l.strip()][-1])
a, b = last(sys.argv[1]), last(sys.argv[2])
for k in ("wall_seconds", "threads", "result_file"): a.pop(k, None); b.pop(k, None)
if a != b:
    print("JSON differs:", [k for k in a if a.get(k) != b.get(k)], file=sys.stderr); sys.exit(1)
fa, fb = h5py.File(sys.argv[3], "r"), h5py.File(sys.argv[4], "r")
bad = []
def cmp(name, obj):
    if isinstance(obj, h5py.Dataset) and (name not in fb or not np.array_equal(obj[()], fb[name][()])): bad.append(name)
fa.visititems(cmp)
if bad: print("datasets differ:", bad, file=sys.stderr); sys.exit(1)
EOF
check "resume (on 2 threads) = uninterrupted run (1 thread): JSON and every HDF5 dataset bit for bit" \
    "$PY" "$tmp/same_run.py" "$tmp/ck_ref.out" "$tmp/ck_resume.out" "$tmp/ck_ref.h5" "$tmp/ck_resumed.h5"
check "checkpoint step is mid-test (after confinement, before the stop)" "$PY" -c "
import h5py, sys; f = h5py.File('$tmp/ck.h5', 'r'); g = f['checkpoint'].attrs
sys.exit(0 if int(g['test_phase']) == 1 and len(f['stress_strain/step']) > 10 else 1)"
check "the run re-sorted its particles after the checkpoint (the resume crossed an in-run re-sort)" "$PY" -c "
import h5py, json, sys; g = h5py.File('$tmp/ck.h5', 'r')['checkpoint'].attrs
ref = json.loads([l for l in open('$tmp/ck_ref.out').read().splitlines() if l.strip()][-1])
done = int(g['spatial_sorts']) - int(g['test_spatial_sorts0'])
print('re-sorts: before the checkpoint', done, 'whole test', ref['spatial_sorts'])
sys.exit(0 if ref['spatial_sorts'] > done >= 0 else 1)"
bad_input resume_missing  no_such_checkpoint.h5  biaxial --resume "$tmp/no_such_checkpoint.h5"
bad_input resume_notck    "not a pcc_lab checkpoint" biaxial --resume "$tmp/ck_ref.h5"
bad_input prov_result     "biaxial_result"  biaxial --sample "$tmp/ck_ref.h5" "${SMALL[@]}" "${QUIET[@]}"
bad_input resume_with_set --resume            biaxial --resume "$tmp/ck.h5" --set sample.rmin=1e-3
# a checkpoint edited after it was written (issue 30, scope 4): refused naming what differs
ck_edit() {  # ck_edit DST PYTHON (f: the open copy of ck.h5)
    cp "$tmp/ck.h5" "$1"; "$PY" -c "import h5py,sys
f=h5py.File(sys.argv[1],'a')
$2" "$1"
}
ck_edit "$tmp/ck_step.h5" "f['checkpoint'].attrs['test_loading_start_step']=-5"
ck_edit "$tmp/ck_cfg.h5" "f.attrs['config']=f.attrs['config'].replace('confining_stress: 1.0e+07','confining_stress: 5.0e+06')"
ck_edit "$tmp/ck_col.h5" "d=f['stress_strain/axial_stress'][()]; d[3]*=1.0000001; f['stress_strain/axial_stress'][...]=d"
ck_edit "$tmp/ck_nodigest.h5" "del f.attrs['content_digest_objects']"
bad_input ck_tampered_step "/checkpoint@test_loading_start_step (changed)" biaxial --resume "$tmp/ck_step.h5"
bad_input ck_tampered_cfg  "/@config (changed)"                        biaxial --resume "$tmp/ck_cfg.h5"
bad_input ck_tampered_col  "/stress_strain/axial_stress (changed)"      biaxial --resume "$tmp/ck_col.h5"
bad_input ck_foreign       "no content digest"                        biaxial --resume "$tmp/ck_nodigest.h5"
bad_input ck_no_every     --checkpoint-every  biaxial "${SMALL[@]}" --checkpoint "$tmp/x.h5"

# ================================================================ 9d. a full disk
full="$tmp/full"
mkdir -p "$full"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=200k tmpfs "$full" 2>/dev/null; then
    # an earlier result of the same kind (a file of another kind is not replaced at all: issue 30)
    "$PY" -c "import h5py,sys; f=h5py.File(sys.argv[1],'w'); f.attrs['kind']='biaxial_result'; f.attrs['note']='previous result'" "$full/r.h5"
    cp "$full/r.h5" "$tmp/r_before.h5"
    run full_disk biaxial "${SMALL[@]}" "${QUIET[@]}" --out "$full/r.h5"
    check "full disk: exit 1" rc_is full_disk 1
    check "full disk: the message names the file and the cause" grep -q "No space left.*\|r.h5.*No space" "$tmp/full_disk.err"
    check "full disk: no JSON on stdout" no_json full_disk
    check "full disk: the earlier file at --out is kept" cmp -s "$full/r.h5" "$tmp/r_before.h5"
    check "full disk: no partial file left" test ! -e "$full/r.h5.part"
    umount "$full"
else
    echo "note - full-disk check skipped: cannot mount a small tmpfs here (needs root)"
fi
bad_input out_no_dir "does not exist" biaxial "${SMALL[@]}" "${QUIET[@]}" --out "$tmp/no_such_dir/r.h5"
bad_input config_dir "is a folder"    biaxial --config "$tmp" "${QUIET[@]}"
bad_input campaign_out_file "is a file" campaign --matrix table7 --out "$tmp/version.out"

# ================================================================ 10. bench
# The shared peer case (10 000 disks) when the workspace has it; every check also runs on a generated
# 30 x 30 bonded square lattice, so a missing case never passes unchecked.
gen_dir="$tmp/gencase"
"$PY" - "$gen_dir" <<'EOF'
import os, sys
d = sys.argv[1]; os.makedirs(d, exist_ok=True)
n, r = 30, 0.5 * 0.998
with open(os.path.join(d, "packing.txt"), "w") as f:
    for a in range(n):
        for b in range(n):
            f.write("%.10f %.10f %.10f\n" % (0.5 + a, 0.5 + b, r))
with open(os.path.join(d, "bonds.txt"), "w") as f:
    for a in range(n):
        for b in range(n):
            k = a * n + b
            if a + 1 < n: f.write("%d %d 1.0\n" % (k, k + n))
            if b + 1 < n: f.write("%d %d 1.0\n" % (k, k + 1))
with open(os.path.join(d, "walls.in"), "w") as f:
    f.write("variable ybot equal 0.0\nvariable ytop0 equal %.10f\nvariable H0 equal %.10f\n" % (n, n))
EOF
run bench_gen bench --case "$gen_dir" --threads 1 --steps 200
check "bench on the generated case: 900 disks, 1740 bonds, ns_per_particle_step > 0" \
    jq "$tmp/bench_gen.out" "d['particles'] == 900 and d['bonds'] == 1740 and d['ns_per_particle_step'] > 0 and d['ns_per_bond_step'] > 0"
run bench_gen_tile bench --case "$gen_dir" --threads 1 --steps 20 --tile 2
check "bench --tile 2 on the generated case: 4 copies (3600 disks, 6960 bonds), peak_rss_mb > 0" \
    jq "$tmp/bench_gen_tile.out" "d['particles'] == 3600 and d['bonds'] == 6960 and d['tile'] == 2 and d['peak_rss_mb'] > 0"
run bench_gen_scalar bench --case "$gen_dir" --threads 1 --steps 200 --backend scalar
check "bench --backend scalar: JSON backend scalar, the same top-wall force as auto, bit for bit" \
    jq "$tmp/bench_gen_scalar.out" "d['backend'] == 'scalar' and d['top_wall_force'] == __import__('json').loads(open('$tmp/bench_gen.out').read().splitlines()[-1])['top_wall_force'] and d['top_wall_force'] != 0"
check "bench (auto): JSON backend is one of scalar, avx2, avx512" \
    jq "$tmp/bench_gen.out" "d['backend'] in ('scalar', 'avx2', 'avx512')"
run bench_gen_hilbert bench --case "$gen_dir" --threads 1 --steps 200 --order hilbert
check "bench --order hilbert: JSON order hilbert, top-wall force within 1e-9 of rows (only the summation order differs); rows by default" \
    jq "$tmp/bench_gen_hilbert.out" "d['order'] == 'hilbert' and abs(d['top_wall_force'] / __import__('json').loads(open('$tmp/bench_gen.out').read().splitlines()[-1])['top_wall_force'] - 1) < 1e-9 and __import__('json').loads(open('$tmp/bench_gen.out').read().splitlines()[-1])['order'] == 'rows'"
check "bench: bytes_per_particle_by_structure names particles, bonds, pairs and the link records, their sum engine_total" \
    jq "$tmp/bench_gen.out" "all(d['bytes_per_particle_by_structure'][k] > 0 for k in ('particles', 'bonds', 'pairs', 'link_chunks', 'link_cold')) and abs(sum(v for k, v in d['bytes_per_particle_by_structure'].items() if k != 'engine_total') - d['bytes_per_particle_by_structure']['engine_total']) < 1e-6"
bad_input bench_tile0 --tile bench --case "$gen_dir" --tile 0
bad_input bench_badorder --order bench --case "$gen_dir" --steps 10 --order morton
bad_input bench_badbackend simulation.backend bench --case "$gen_dir" --steps 10 --backend sse9
# spoiled case files: each is exit 2 naming the file and the line (no crash, no run)
spoil() {  # spoil NAME FILE SED-EXPR NEEDLE
    local d="$tmp/spoil_$1"
    rm -rf "$d"; cp -r "$gen_dir" "$d"
    sed -i "$3" "$d/$2"
    bad_input "bench_$1" "$4" bench --case "$d" --steps 10
}
spoil huge_index bonds.txt   '1s/^0 30 /0 2000000000 /' "bonds.txt line 1"
spoil neg_index  bonds.txt   '1s/^0 30 /-3 30 /'        "bonds.txt line 1"
spoil self_bond  bonds.txt   '1s/^0 30 /0 0 /'          "bonds.txt line 1"
spoil dup_bond   bonds.txt   '1p'                       "duplicate bond"
spoil nan_radius packing.txt '1s/ [0-9.]*$/ nan/'       "packing.txt line 1"
spoil neg_radius packing.txt '1s/ [0-9.]*$/ -0.4/'      "packing.txt line 1"
spoil garbage    packing.txt '3s/.*/garbage/'           "packing.txt line 3"
spoil empty      packing.txt 'd'                        "no particle"
case_dir="$SRC/../shared/bench/peer-2d-bonded/lammps"
if [ -d "$case_dir" ]; then
    run bench bench --case "$case_dir" --threads 1 --steps 200
    check "bench --case peer-2d-bonded/lammps: JSON threads, particles 10000, bonds 20786, steps 200" \
        jq "$tmp/bench.out" "'threads' in d and d['particles'] == 10000 and d['bonds'] == 20786 and d['steps'] == 200"
    run bench_tile bench --case "$case_dir" --threads 1 --steps 20 --tile 2
    check "bench --tile 2: 4 copies (40000 disks, 83144 bonds)" \
        jq "$tmp/bench_tile.out" "d['particles'] == 40000 and d['bonds'] == 83144 and d['tile'] == 2 and d['peak_rss_mb'] > 0"
else
    echo "note - the shared peer case is not in this workspace ($case_dir): checked on the generated case only"
fi
run bench_nocase bench --threads 1 --steps 10
check "bench without --case: exit 2" rc_is bench_nocase 2
check "bench without --case: no JSON on stdout" no_json bench_nocase

# ================================================================ the test types and the envelope (issue 27)
run ucs ucs "${SMALL[@]}" "${QUIET[@]}" --seed 1
check "ucs: exit 0, JSON ucs_mpa, E, nu, test_type ucs, post_peak" \
    jq "$tmp/ucs.out" "d['test_type'] == 'ucs' and 150 < d['ucs_mpa'] < 250 and d['youngs_modulus_gpa'] > 0 and d['poisson_ratio'] > 0 and d['stop_reason'] == 'post_peak' and d['confining_stress_mpa'] == 0"
run brazilian brazilian "${SMALL[@]}" "${QUIET[@]}" --seed 1 --set sample.diameter=0.03
check "brazilian: exit 0, tensile_strength_mpa = (2/pi) peak platen stress, E and nu null" \
    jq "$tmp/brazilian.out" "abs(d['tensile_strength_mpa'] - 2/3.141592653589793*d['peak_axial_stress_mpa']) < 1e-9*d['tensile_strength_mpa'] and d['youngs_modulus_gpa'] is None and d['poisson_ratio'] is None and d['test_type'] == 'brazilian'"
run tension tension "${SMALL[@]}" "${QUIET[@]}" --seed 1
check "tension: exit 0, tensile_strength_mpa below the ucs, only tensile cracks dominate" \
    jq "$tmp/tension.out" "d['test_type'] == 'direct_tension' and 0 < d['tensile_strength_mpa'] < 150 and d['tensile_cracks'] > d['shear_cracks'] and d['poisson_ratio'] is None"
bad_input brazilian_flaws  --flaws              brazilian "${SMALL[@]}" "${QUIET[@]}" --flaws two_flaw_beta45
bad_input bad_test_type    test.type            biaxial "${SMALL[@]}" "${QUIET[@]}" --set test.type=shear_box
bad_input bad_shape        sample.shape         ucs "${SMALL[@]}" "${QUIET[@]}" --set sample.shape=ellipse
bad_input small_disc       sample.diameter      brazilian "${SMALL[@]}" "${QUIET[@]}" --set sample.diameter=0.002
bad_input disc_for_ucs     "rectangular specimen" biaxial "${SMALL[@]}" "${QUIET[@]}" --set sample.shape=disc --set sample.diameter=0.03
bad_input env_one_conf     "two different"      envelope "${SMALL[@]}" "${QUIET[@]}" --confinements 10,10 --out "$tmp/env_bad"
bad_input env_conf_text    --confinements       envelope "${SMALL[@]}" "${QUIET[@]}" --confinements 0,five --out "$tmp/env_bad2"
bad_input env_no_out       --out                envelope "${SMALL[@]}" "${QUIET[@]}" --confinements 0,10
run envelope envelope "${SMALL[@]}" "${QUIET[@]}" --confinements 0,10 --seeds 1 --out "$tmp/env" --workers 2
check "envelope 0,10 MPa: exit 0, Mohr-Coulomb and Hoek-Brown, 2 points, CI null with one seed" \
    jq "$tmp/envelope.out" "d['points'] == 2 and 0 < d['friction_angle_deg'] < 60 and d['cohesion_mpa'] > 0 and d['hoek_brown_mi'] > 0 and d['cohesion_ci95_mpa'] is None and d['ran'] == 2"
run envelope_again envelope "${SMALL[@]}" "${QUIET[@]}" --confinements 0,10 --seeds 1 --out "$tmp/env" --workers 2
check "envelope resumed: the runs are skipped" jq "$tmp/envelope_again.out" "d['skipped'] == 2 and d['ran'] == 0"
check "envelope resumed: the same fit" test "$(jval "$tmp/envelope.out" cohesion_mpa)" = "$(jval "$tmp/envelope_again.out" cohesion_mpa)"
check "envelope_points.csv: a header and 2 points" bash -c "[ \$(wc -l < '$tmp/env/envelope_points.csv') = 3 ]"

# ================================================================ time in the lab (issue 28)
run creep creep "${SMALL[@]}" "${QUIET[@]}" --seed 1 --set test.type=ucs --set test.confining_stress=0 --stress-ratio 0.95 \
    --peak-mpa 193.86593639773287 --max-days 10 --out "$tmp/creep.h5"
check "creep: exit 0, failed with a time to failure, stages, the curve, result file" \
    jq "$tmp/creep.out" "d['test_type'] == 'creep' and d['failed'] is True and 0 < d['time_to_failure_days'] < 10 and len(d['curve']['days']) > 5 and d['result_file'].endswith('creep.h5') and d['psc_rate_factor'] == 1.0"
check "creep result: /creep table with the JSON's rows" "$PY" -c "import h5py,json,sys; f=h5py.File(sys.argv[1]); j=json.load(open(sys.argv[2])); assert list(f['creep/days'][()]) == j['curve']['days'] and f.attrs['kind'] in (b'creep_result', 'creep_result')" "$tmp/creep.h5" "$tmp/creep.out"
run front_fit front-fit --solution pH3
check "front-fit pH3: D, lambda, misfit < 0.01, penetration depth" \
    jq "$tmp/front_fit.out" "0 < d['solutions']['pH3']['diffusivity'] < 1e-9 and d['solutions']['pH3']['rate_factor'] >= 1 and d['solutions']['pH3']['max_error'] < 0.01 and list(d['solutions']) == ['pH3']"
run corrode_front corrode "${SMALL[@]}" "${QUIET[@]}" --seed 1 --solution pH3 --days 5 --set corrosion.model=front --out "$tmp/front.h5"
check "corrode front: the small sample's mean above Eq. 9's 0.087 (it corrodes faster than the reference), the constants" \
    jq "$tmp/corrode_front.out" "d['corrosion_model'] == 'front' and 0.0869 < d['bond_damage'] < 0.2 and d['front_rate_factor'] > 1 and d['front_penetration_depth'] > 0"
run probe_map probe --sample "$tmp/front.h5" --set sample.rmin=0.4e-3 --out "$tmp/map.h5"
check "probe of the front: damage falls from the faces inwards; map file" \
    jq "$tmp/probe_map.out" "d['profile_damage'][0] > d['profile_damage'][-1] + 0.05 and d['map_nx'] == 40 and d['map_file'].endswith('map.h5')"
bad_input creep_ratio      creep.stress_ratio   creep "${SMALL[@]}" "${QUIET[@]}" --stress-ratio 1.5
bad_input creep_days       --days               creep "${SMALL[@]}" "${QUIET[@]}" --stress-ratio 0.9 --days 5
bad_input creep_brazilian  test.type            creep "${SMALL[@]}" "${QUIET[@]}" --stress-ratio 0.9 --set test.type=brazilian --set sample.shape=disc --set sample.diameter=0.03
bad_input corr_model       corrosion.model      corrode "${SMALL[@]}" "${QUIET[@]}" --solution pH3 --days 5 --set corrosion.model=wave --out "$tmp/x.h5"
bad_input corr_faces       corrosion.exposed_faces corrode "${SMALL[@]}" "${QUIET[@]}" --solution pH3 --days 5 --set corrosion.model=front --set corrosion.exposed_faces=left --out "$tmp/x.h5"
bad_input front_disc       corrosion.model      brazilian "${SMALL[@]}" "${QUIET[@]}" --set sample.diameter=0.03 --solution pH3 --days 5 --set corrosion.model=front
bad_input front_tiny_d     front_diffusivity    corrode "${SMALL[@]}" "${QUIET[@]}" --solution pH3 --days 5 --set corrosion.model=front --set corrosion.front_diffusivity=1e-14 --out "$tmp/x.h5"
bad_input axial_below      corrosion.axial_stress corrode "${SMALL[@]}" "${QUIET[@]}" --solution pH3 --days 5 --set corrosion.axial_stress=1e6 --set corrosion.confining_stress=5e6 --out "$tmp/x.h5"

# ================================================================ hardening, round two (issue 30)
bad_input huge_width       sample.width         check --set sample.width=1e308
bad_input tiny_rmin        sample.rmin          check --set sample.rmin=1e-300
bad_input strength_std     material.bond_normal_strength_std check --set material.bond_normal_strength_std=1e12
bad_input corr_increments  corrosion.increments check --set corrosion.increments=2000000000 --solution pH3 --days 10
bad_input corr_cost        corrosion.relax_steps check --set corrosion.increments=100000 --set corrosion.relax_steps=100000 --solution pH3 --days 10
mkfifo "$tmp/fifo.h5" "$tmp/fifo.yaml"
# a FIFO blocked forever (issue 30): refused before opening; `timeout` turns a regression into exit 124
fifo_case() {
    local name=$1; shift
    timeout 20 "$BIN" "$@" >"$tmp/$name.out" 2>"$tmp/$name.err"
    local rc=$?
    if [ "$rc" = 2 ] && grep -qF "not a regular file" "$tmp/$name.err"; then ok "FIFO refused ($name): exit 2, named"
    else bad "FIFO ($name): exit $rc (want 2), stderr: $(head -c 300 "$tmp/$name.err")"; fi
}
fifo_case fifo_sample biaxial "${SMALL[@]}" "${QUIET[@]}" --sample "$tmp/fifo.h5"
fifo_case fifo_result cracks --result "$tmp/fifo.h5"
fifo_case fifo_resume biaxial --resume "$tmp/fifo.h5" --quiet
fifo_case fifo_config biaxial --config "$tmp/fifo.yaml" --quiet
run gen_inout genesis "${SMALL[@]}" "${QUIET[@]}" --out "$tmp/inout.h5"
cp "$tmp/inout.h5" "$tmp/inout_before.h5"
bad_input corrode_inout    "input file itself"  corrode "${SMALL[@]}" "${QUIET[@]}" --sample "$tmp/inout.h5" --solution pH3 --days 5 --out "$tmp/inout.h5"
check "corrode --out = --sample: the input sample is untouched" cmp -s "$tmp/inout.h5" "$tmp/inout_before.h5"
# a planted .part symlink is not followed: the file outside is untouched, the output is a regular file
printf 'fifteen bytes!\n' > "$tmp/victim.txt"
ln -s "$tmp/victim.txt" "$tmp/v.h5.part"
run part_link genesis "${SMALL[@]}" "${QUIET[@]}" --out "$tmp/v.h5"
check "--out with a planted .part symlink: exit 0, the link's target untouched, the output a regular file" \
    bash -c "[ \"\$(cat '$tmp/part_link.rc')\" = 0 ] && [ \"\$(cat '$tmp/victim.txt')\" = 'fifteen bytes!' ] && [ -f '$tmp/v.h5' ] && [ ! -L '$tmp/v.h5' ]"
# the kind is required: a result with its kind attribute deleted is not a sample (issue 30)
cp "$tmp/ck_ref.h5" "$tmp/nokind.h5"
cp "$tmp/nokind.h5" "$tmp/nokind_digest.h5"
"$PY" -c "import h5py,sys; f=h5py.File(sys.argv[1],'a'); del f.attrs['kind']" "$tmp/nokind_digest.h5"
"$PY" -c "import h5py,sys; f=h5py.File(sys.argv[1],'a'); del f.attrs['kind']; del f.attrs['content_digest']; del f.attrs['content_digest_objects']" "$tmp/nokind.h5"
bad_input sample_no_kind   "no root 'kind'"   biaxial --sample "$tmp/nokind.h5" "${SMALL[@]}" "${QUIET[@]}"
bad_input sample_no_kind_d "no root 'kind'"   biaxial --sample "$tmp/nokind_digest.h5" "${SMALL[@]}" "${QUIET[@]}"
# every file pcc_lab writes carries a content digest (issue 30): a sample changed after it was written (a
# zeroed block of bond stiffnesses that still reads as numbers) is refused naming the dataset; a zeroed
# block under a string attribute, on which libhdf5 1.10 loops for ever, is refused by the read deadline
cp "$tmp/inout_before.h5" "$tmp/zeroed_kn.h5"
"$PY" -c "import h5py,sys; f=h5py.File(sys.argv[1],'a'); d=f['bonds/kn'][()]; d[:50]=0; f['bonds/kn'][...]=d" "$tmp/zeroed_kn.h5"
bad_input sample_changed   "/bonds/kn (changed)" probe --sample "$tmp/zeroed_kn.h5"
"$PY" -c "import sys; d=bytearray(open(sys.argv[1],'rb').read()); d[4096:8192]=bytes(4096); open(sys.argv[2],'wb').write(d)" \
    "$tmp/inout_before.h5" "$tmp/zeroed_block.h5"
export PCC_LAB_READ_TIMEOUT_S=3
run zeroed_block probe --sample "$tmp/zeroed_block.h5"
unset PCC_LAB_READ_TIMEOUT_S
check "a zeroed 4 KB block in a sample: exit 2 naming the file, no hang" \
    bash -c "[ \"\$(cat '$tmp/zeroed_block.rc')\" = 2 ] && grep -qF 'zeroed_block.h5' '$tmp/zeroed_block.err'"
# the sample's records are validated as wholes (issue 30): short /contacts, a contact to a missing particle,
# a duplicate bond
edit_sample() {  # edit_sample NAME PYTHON-STATEMENTS-ON-f
    cp "$tmp/inout_before.h5" "$tmp/$1.h5"
    "$PY" -c "import h5py,sys,numpy as np
f=h5py.File(sys.argv[1],'a')
def put(name, data):
    a=dict(f[name].attrs); del f[name]; f[name]=data
    for k,v in a.items(): f[name].attrs[k]=v
$2
for k in ('content_digest', 'content_digest_objects'): f.attrs.pop(k, None)  # a user's own edit: checked record by record
f.close()" "$tmp/$1.h5"
}
edit_sample short_contacts "put('contacts/fs', f['contacts/fs'][()][:10])"
bad_input short_contacts   "/contacts datasets differ in length" biaxial --sample "$tmp/short_contacts.h5" "${SMALL[@]}" "${QUIET[@]}"
edit_sample contact_index "c=f['contacts/j'][()]; c[3]=123456; put('contacts/j', c)"
bad_input contact_index    "/contacts/i, j"     biaxial --sample "$tmp/contact_index.h5" "${SMALL[@]}" "${QUIET[@]}"
edit_sample dup_bond "import numpy as np
for k in ('i','j','radius0','damage','radius','kn','ks','fn','fs','moment','sigma_c','tau_c','intact','mode'):
    d=f['bonds/'+k][()]; d[1]=d[0]; put('bonds/'+k, d)"
bad_input dup_bond         "bonded twice"       biaxial --sample "$tmp/dup_bond.h5" "${SMALL[@]}" "${QUIET[@]}"
# a campaign on a read-only file system: exit 2 naming --out (was exit 1, internal error); a 0-byte
# .failed.json (a full disk) is a failed run in the summary, not an internal error
rofs="$tmp/rofs"
mkdir -p "$rofs"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o ro,size=1m tmpfs "$rofs" 2>/dev/null; then
    bad_input campaign_rofs "campaign --out"  campaign --matrix table7 --seeds 1 --out "$rofs/c" "${SMALL[@]}" "${QUIET[@]}"
    umount "$rofs"
else
    echo "skip - campaign on a read-only file system (needs root and tmpfs)"
fi
mkdir -p "$tmp/camp0/runs"
: > "$tmp/camp0/runs/pH3_beta45_seed1.failed.json"
run camp0 campaign --matrix table7 --seeds 1 --out "$tmp/camp0" --summary-only "${SMALL[@]}"
check "campaign --summary-only with a 0-byte .failed.json: exit 0, the run listed as failed" \
    bash -c "[ \"\$(cat '$tmp/camp0.rc')\" = 0 ] && grep -q 'unreadable' '$tmp/camp0/table8.md'"
# the inverse-analysis CSV read strictly (issue 30)
printf 'solution,days,peak_mpa\npH3,60abc,150\n' > "$tmp/inv_bad1.csv"
printf 'solution,days,peak_mpa\npH3,60,1e308xyz\n' > "$tmp/inv_bad2.csv"
printf 'solution,days,peak_mpa\npH3,inf,150\n' > "$tmp/inv_bad3.csv"
printf 'solution,days,peak_mpa\npH3,60,150,7\n' > "$tmp/inv_bad4.csv"
printf 'solution,days,peak_mpa\npH3,60,150\npH3,60,140\n' > "$tmp/inv_bad5.csv"
bad_input inv_suffix       "days must be a finite number"     inverse --targets "$tmp/inv_bad1.csv"
bad_input inv_suffix2      "peak_mpa must be a finite number" inverse --targets "$tmp/inv_bad2.csv"
bad_input inv_inf          "days must be a finite number"     inverse --targets "$tmp/inv_bad3.csv"
bad_input inv_4th          "expected 3 fields"                inverse --targets "$tmp/inv_bad4.csv"
bad_input inv_dup          "given twice"                      inverse --targets "$tmp/inv_bad5.csv"
bad_input inv_both         "exclude each other"               inverse --targets "$tmp/inv_bad5.csv" --forward-check
# a file of another kind is not replaced
bad_input sample_over_other "not replaced"      genesis "${SMALL[@]}" "${QUIET[@]}" --out "$tmp/creep.h5"
bad_input result_over_sample "not replaced"     biaxial "${SMALL[@]}" "${QUIET[@]}" --out "$tmp/inout.h5"
printf 'not hdf5\n' > "$tmp/notes.txt"
bad_input sample_over_text  "not replaced"      genesis "${SMALL[@]}" "${QUIET[@]}" --out "$tmp/notes.txt"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
