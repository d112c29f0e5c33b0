#!/usr/bin/env bash
# The package installed (DESTDIR install of this build into a temporary folder) works on its own: no source
# path is compiled in, every file a launch needs is there (config, data, launch, rviz, scripts, nodes), and
# `roslaunch pcc_lab triaxial_test.launch` on a small sample writes the HDF5, JSON and PNG; rosrun finds
# run_test, and its exit status is the test's.
#   test/install_space.sh BUILD_DIR      (CTest: install_space)
set -u
build=${1:?usage: install_space.sh BUILD_DIR}
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
ok() { echo "PASS $1"; }
bad() { echo "FAIL $1"; fail=1; }

if ! DESTDIR="$tmp/root" cmake --install "$build" >"$tmp/install.log" 2>&1; then
  bad "cmake --install"; tail -20 "$tmp/install.log"; exit 1
fi
prefix=$(grep -m1 '^CMAKE_INSTALL_PREFIX:' "$build/CMakeCache.txt" | cut -d= -f2)
inst="$tmp/root$prefix"
[ -f "$inst/setup.bash" ] && ok "installed into $inst" || { bad "no $inst/setup.bash"; exit 1; }

for f in share/pcc_lab/config/default.yaml share/pcc_lab/config/schema.yaml share/pcc_lab/data/table2_nmr_porosity.csv \
         share/pcc_lab/launch/triaxial_test.launch share/pcc_lab/launch/lab.launch share/pcc_lab/rviz/pcc_lab.rviz \
         share/pcc_lab/scripts/plot_result.py share/pcc_lab/scripts/run_test share/pcc_lab/scripts/loopback \
         lib/pcc_lab/pcc_lab lib/pcc_lab/pcc_sim_node lib/pcc_lab/load_frame_node.py lib/pcc_lab/data_logger_node.py \
         lib/libpcc_core.so lib/libpcc_loopback.so; do
  [ -e "$inst/$f" ] || bad "missing from the install: $f"
done
[ $fail = 0 ] && ok "every file a launch needs is installed"
if grep -a -q -F "$src" "$inst/lib/libpcc_core.so" "$inst/lib/pcc_lab/pcc_lab" "$inst/lib/pcc_lab/pcc_sim_node"; then
  bad "a source path ($src) is compiled into the installed binaries"
else ok "no source path in the installed binaries"; fi

# a clean environment: only the install space (and the system's ROS), not the devel space or the source tree
run() { env -i HOME="$HOME" PATH=/usr/bin:/bin LANG=C.UTF-8 ROS_HOSTNAME=localhost bash -c \
          'set +u; source "$1/setup.bash"; shift; cd "$0" && exec "$@"' "$tmp" "$inst" "$@"; }
share=$(run rospack find pcc_lab)
[ "$share" = "$inst/share/pcc_lab" ] && ok "rospack find pcc_lab: the install" || bad "rospack find pcc_lab: '$share'"
out=$(run "$inst/lib/pcc_lab/pcc_lab" config 2>&1 | head -3)
grep -q "seed: 1" <<<"$out" && ok "the installed CLI reads its config/default.yaml" || bad "pcc_lab config: $out"

small='overrides:=sample.width=0.016 sample.height=0.032 sample.rmin=0.0004 test.axial_strain_rate=5'
run roslaunch -p 11551 pcc_lab triaxial_test.launch "$small" threads:=1 nmr:=false output_dir:="$tmp/out" \
    test_name:=inst >"$tmp/launch.log" 2>&1
for e in h5 json png; do
  [ -s "$tmp/out/inst.$e" ] && ok "roslaunch from the install space wrote inst.$e" || bad "no inst.$e"
done
! grep -q "REQUIRED process" "$tmp/launch.log" && ok "roslaunch triaxial_test.launch: a normal finish prints no REQUIRED-process-died" || \
  bad "roslaunch triaxial_test.launch printed 'REQUIRED process ... has died' on a normal finish"
grep -q '"result": "done"' "$tmp/out/inst.json" 2>/dev/null && ok "the test ran to its summary" || {
  bad "the installed test did not finish"; tail -30 "$tmp/launch.log"; }
# one result format: the logger's file holds the final sample state, so the CLI re-analyses it
cr=$(run "$inst/lib/pcc_lab/pcc_lab" cracks --result "$tmp/out/inst.h5" 2>&1 | tail -1)
if /usr/bin/python3 -c "import json,sys; d=json.loads(sys.argv[1]); assert d['peak_axial_stress_mpa'] > 0" "$cr" 2>/dev/null; then
  ok "pcc_lab cracks --result reads the data logger's file"
else bad "pcc_lab cracks --result on the logger's file: $cr"; fi
/usr/bin/python3 -c "import h5py,sys; f=h5py.File(sys.argv[1],'r'); assert 'particles' in f and 'bonds' in f" \
    "$tmp/out/inst.h5" && ok "the logger's file has /particles and /bonds" || bad "no /particles or /bonds in the logger's file"
run rosrun pcc_lab run_test -p 11552 solution:=acid days:=3 "$small" threads:=1 nmr:=false logger:=false \
    output_dir:="$tmp/out2" >"$tmp/run_test.log" 2>&1
rc=$?
[ $rc = 2 ] && ok "rosrun pcc_lab run_test from the install: a bad solution exits 2" || {
  bad "rosrun pcc_lab run_test: exit $rc (want 2)"; tail -20 "$tmp/run_test.log"; }
# issue 31: the campaign runner from the install finds the data logger and the NMR node (lib/pcc_lab), and
# env_loader.sh (the remote host's environment of a pool) works from the install and from a built checkout,
# with PCC_LAB_SETUP read from ~/.pcc_lab_host.env
dry=$(run /usr/bin/python3 "$inst/share/pcc_lab/scripts/run_campaign.py" --dry-run --only pH3 --seeds 1 --days 60 \
      --output-dir "$tmp/camp" 2>&1 | head -3)
grep -q "logger True, nmr True" <<<"$dry" && ok "run_campaign.py from the install runs the logger and the NMR probe" || \
  bad "run_campaign.py from the install: $dry"
loader_pkgpath() {  # loader_pkgpath HOME LOADER: ROS_PACKAGE_PATH as the loader leaves it, in a clean environment
  env -i HOME="$1" PATH=/usr/bin:/bin LANG=C.UTF-8 bash "$2" bash -c 'echo "$ROS_PACKAGE_PATH|${ROS_IP:-}"'
}
mkdir -p "$tmp/home_a" "$tmp/home_b"
r=$(loader_pkgpath "$tmp/home_a" "$inst/share/pcc_lab/scripts/env_loader.sh" 2>&1)
grep -q "$inst/share" <<<"$r" && ok "env_loader.sh from the install sources the install" || bad "env_loader.sh (install): $r"
r=$(loader_pkgpath "$tmp/home_a" "$src/scripts/env_loader.sh" 2>&1)
grep -q "pcc_lab\|$src" <<<"$r" && [ "${r#*|}" = "" ] && ok "env_loader.sh from the built checkout sources its devel space" || \
  bad "env_loader.sh (checkout): $r"
printf 'export PCC_LAB_SETUP=%s/setup.bash\nexport ROS_IP=127.0.0.1\n' "$inst" >"$tmp/home_b/.pcc_lab_host.env"
r=$(loader_pkgpath "$tmp/home_b" "$src/scripts/env_loader.sh" 2>&1)
grep -q "$inst/share" <<<"$r" && [ "${r#*|}" = "127.0.0.1" ] && \
  ok "env_loader.sh: PCC_LAB_SETUP and ROS_IP from ~/.pcc_lab_host.env" || bad "env_loader.sh with a host env: $r"
exit $fail
