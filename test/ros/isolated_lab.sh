#!/usr/bin/env bash
# The lab in a private network namespace (scripts/isolated.sh): a tiny triaxial test runs to its summary,
# and while it runs no socket of pcc_sim_node is visible (let alone reachable) outside the namespace.
#   test/ros/isolated_lab.sh BUILD_DIR      (CTest: ros_isolated_lab; skipped with a reason without root/unshare)
set -u
build=${1:?usage: isolated_lab.sh BUILD_DIR}
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
if ! unshare --net true 2>/dev/null && ! unshare --user --map-root-user --net true 2>/dev/null; then
    echo "SKIP: this machine cannot create a network namespace (unshare); nothing to check"; exit 0
fi
set +u; source "$build/devel/setup.bash"; set -u
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$src/scripts/isolated.sh" roslaunch -p 11511 pcc_lab triaxial_test.launch logger:=false nmr:=false plot:=false \
    threads:=1 "overrides:=sample.width=0.016 sample.height=0.032 sample.rmin=0.0004 test.axial_strain_rate=5" \
    output_dir:="$out" test_name:=iso >"$out/launch.log" 2>&1 &
pid=$!
# the isolated lab's pcc_sim_node: the one in another network namespace than this shell (other labs of a
# parallel test run live in this one and may listen here: they are not this lab)
here_ns=$(readlink /proc/self/ns/net)
seen=0
isolated=0
for _ in $(seq 1 40); do
    sleep 0.5
    for p in $(pgrep -f pcc_sim_node); do
        ns=$(readlink /proc/$p/ns/net 2>/dev/null) || continue
        [ "$ns" = "$here_ns" ] && continue
        isolated=1
        ss -ltnp 2>/dev/null | grep -q "pid=$p," && seen=1
    done
done
wait $pid; rc=$?
fail=0
if [ $rc -eq 0 ] && [ -s "$out/iso.json" ]; then echo "PASS isolated lab: the test ran to its summary"; else
    echo "FAIL isolated lab: roslaunch rc $rc, no summary"; tail -20 "$out/launch.log"; fail=1; fi
if [ $isolated -eq 1 ]; then echo "PASS isolated lab: its pcc_sim_node ran in a network namespace of its own"; else
    echo "FAIL isolated lab: no pcc_sim_node in another network namespace (not isolated)"; fail=1; fi
if [ $seen -eq 0 ]; then echo "PASS isolated lab: no pcc_sim_node socket outside the namespace"; else
    echo "FAIL isolated lab: a pcc_sim_node socket was visible outside"; fail=1; fi
exit $fail
