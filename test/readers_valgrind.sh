#!/usr/bin/env bash
# CTest readers_valgrind (issue 30, scope 1): the HDF5 readers under valgrind on tampered files: columns of a
# record that disagree in length (/cracks/y short in a result, /contacts/fs short in a sample), a contact to
# a missing particle, a duplicate bond, no kind attribute; each must exit 2 naming the problem with 0
# invalid reads, and a good sample must read clean. valgrind masks AVX-512 from CPUID: the engine runs avx2.
#   bash test/readers_valgrind.sh PCC_LAB_BINARY
set -uo pipefail
BIN=$1
command -v valgrind >/dev/null || { echo "readers_valgrind: skipped (valgrind not installed: scripts/setup.sh installs it)"; exit 77; }
PY=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
SMALL=(--set sample.width=0.02 --set sample.height=0.04 --set sample.rmin=0.4e-3 --set test.axial_strain_rate=5 --threads 1 --quiet)
"$BIN" genesis "${SMALL[@]}" --out "$tmp/good.h5" >/dev/null || { echo "FAIL: genesis"; exit 1; }
"$BIN" biaxial --sample "$tmp/good.h5" "${SMALL[@]}" --out "$tmp/result.h5" >/dev/null || { echo "FAIL: biaxial"; exit 1; }
edit() {  # edit SRC DST PYTHON (f: the open file; put(name, data) replaces a dataset keeping its attributes)
  cp "$1" "$2"
  "$PY" -c "import h5py,sys
f=h5py.File(sys.argv[1],'a')
def put(name, data):
    a=dict(f[name].attrs); del f[name]; f[name]=data
    for k,v in a.items(): f[name].attrs[k]=v
$3
if not ${KEEP_DIGEST:-0}:  # a user's own edit: checked record by record
    for k in ('content_digest', 'content_digest_objects'): f.attrs.pop(k, None)
f.close()" "$2"
}
"$BIN" biaxial --sample "$tmp/good.h5" "${SMALL[@]}" --checkpoint "$tmp/ck.h5" --checkpoint-every 20000 >/dev/null || { echo "FAIL: checkpoint"; exit 1; }
edit "$tmp/result.h5" "$tmp/cracks_short.h5" "put('cracks/y', f['cracks/y'][()][:-5])"
KEEP_DIGEST=1 edit "$tmp/ck.h5" "$tmp/ck_cracks_short.h5" "put('cracks/y', f['cracks/y'][()][:-2])"
edit "$tmp/good.h5" "$tmp/contacts_short.h5" "put('contacts/fs', f['contacts/fs'][()][:10])"
edit "$tmp/good.h5" "$tmp/contact_index.h5" "c=f['contacts/j'][()]; c[3]=123456; put('contacts/j', c)"
edit "$tmp/good.h5" "$tmp/contact_negative.h5" "c=f['contacts/i'][()]; c[0]=-100000000; put('contacts/i', c)"
edit "$tmp/good.h5" "$tmp/dup_bond.h5" "
for k in ('i','j','radius0','damage','radius','kn','ks','fn','fs','moment','sigma_c','tau_c','intact','mode'):
    d=f['bonds/'+k][()]; d[1]=d[0]; put('bonds/'+k, d)"
edit "$tmp/result.h5" "$tmp/no_kind.h5" "del f.attrs['kind']"
fail=0
VG=(valgrind -q --error-exitcode=9 --leak-check=no)
check() {  # check NAME WANT_RC NEEDLE ARGS...
  local name=$1 want=$2 needle=$3; shift 3
  "${VG[@]}" "$BIN" "$@" >"$tmp/$name.out" 2>"$tmp/$name.err"
  local rc=$?
  if [ "$rc" = "$want" ] && { [ -z "$needle" ] || grep -qF -- "$needle" "$tmp/$name.err"; }; then
    echo "ok - $name: exit $rc, no invalid read${needle:+, names '$needle'}"
  else
    echo "FAIL - $name: exit $rc (want $want; 9 = valgrind errors)"; head -c 1500 "$tmp/$name.err"; fail=1
  fi
}
check cracks_short 2 "/cracks/y" cracks --result "$tmp/cracks_short.h5"
check contacts_short 2 "/contacts datasets differ in length" probe --sample "$tmp/contacts_short.h5"
check contact_index 2 "/contacts/i, j" probe --sample "$tmp/contact_index.h5"
check contact_negative 2 "/contacts/i, j" probe --sample "$tmp/contact_negative.h5"
check dup_bond 2 "bonded twice" probe --sample "$tmp/dup_bond.h5"
check no_kind 2 "no root 'kind'" probe --sample "$tmp/no_kind.h5"
VG=(timeout 300 valgrind -q --error-exitcode=9 --leak-check=no)
check ck_cracks_short 2 "/cracks/y (changed)" biaxial --resume "$tmp/ck_cracks_short.h5" --quiet
check good_sample 0 "" probe --sample "$tmp/good.h5"
check good_result 0 "" cracks --result "$tmp/result.h5"
exit $fail
