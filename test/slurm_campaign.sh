#!/usr/bin/env bash
# CTest slurm_campaign (issue 29): a small Table 7 matrix through a one-node Slurm cluster on localhost
# (Debian's slurm-wlm and munge: slurmctld and slurmd started here with a private slurm.conf on free ports)
# gives the local campaign's table8.csv and table8.md byte for byte; one genesis for the seed across the
# array's tasks; a partial array resumes (pcc_lab campaign --slurm lists only the pending tasks).
#   bash test/slurm_campaign.sh PCC_LAB_BINARY
# Needs root (slurmd) and the packages (scripts/setup.sh installs them); exit 77 (skipped) otherwise.
set -euo pipefail
BIN=$1
[ "$(id -u)" = 0 ] || { echo "slurm_campaign: skipped (needs root to start slurmd)"; exit 77; }
for b in slurmctld slurmd sbatch squeue munged; do
  command -v "$b" >/dev/null || { echo "slurm_campaign: skipped ($b not installed: scripts/setup.sh installs slurm-wlm)"; exit 77; }
done
tmp=$(mktemp -d /tmp/pcc_slurm.XXXXXX)
H=$(hostname -s)
port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
P1=$(port); P2=$(port)
mkdir -p "$tmp/state" "$tmp/spool"
cat > "$tmp/slurm.conf" <<CONF
ClusterName=pcctest
SlurmctldHost=$H(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$P1
SlurmdPort=$P2
AuthType=auth/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
NodeName=$H NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=pcc Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$tmp/slurm.conf
started_munge=0
cleanup() {
  scancel --user=root >/dev/null 2>&1 || true
  for p in slurmd slurmctld; do [ -f "$tmp/$p.pid" ] && kill "$(cat "$tmp/$p.pid")" 2>/dev/null || true; done
  [ "$started_munge" = 1 ] && pkill -x munged 2>/dev/null || true
  sleep 1
  rm -rf "$tmp"
}
trap cleanup EXIT
# munge: the packaged key (postinst) and a daemon if none answers
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  [ -f /etc/munge/munge.key ] || mungekey --create >/dev/null 2>&1 || /usr/sbin/create-munge-key -f >/dev/null 2>&1
  mkdir -p /run/munge && chown munge:munge /run/munge
  runuser -u munge -- /usr/sbin/munged
  started_munge=1
  sleep 1
fi
/usr/sbin/slurmctld -f "$SLURM_CONF"
/usr/sbin/slurmd -f "$SLURM_CONF" -N "$H"
for _ in $(seq 60); do sinfo -h -o %t 2>/dev/null | grep -q idle && break; sleep 0.5; done
sinfo -h -o %t | grep -q idle || { echo "FAIL: the one-node cluster did not come up"; tail -20 "$tmp/slurmctld.log" "$tmp/slurmd.log"; exit 1; }

SMALL=(--set sample.width=0.02 --set sample.height=0.04 --set sample.rmin=0.4e-3 --set test.axial_strain_rate=5)
fail=0
ok() { echo "ok - $*"; }
bad() { echo "FAIL - $*"; fail=1; }
wait_idle() {  # until no job of ours is queued or running
  for _ in $(seq 600); do [ -z "$(squeue -h)" ] && return 0; sleep 0.5; done
  echo "jobs left: $(squeue -h)"; return 1
}
# the local campaign runs one case at a time on 2 threads (--threads), the cluster's tasks on 1: the tables
# must still be equal byte for byte (the results do not depend on the layout)
"$BIN" campaign --matrix table7 --seeds 1 --out "$tmp/local" --workers 1 --threads 2 --quiet "${SMALL[@]}" > "$tmp/local.json"
/usr/bin/python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['threads'] == 2" "$tmp/local/runs/air_beta45_seed1.json" \
  && ok "campaign --threads 2: each local run on 2 threads" || bad "campaign --threads 2 was not honoured"
"$BIN" campaign --matrix table7 --seeds 1 --out "$tmp/cluster" --quiet "${SMALL[@]}" --slurm --submit \
    --sbatch-option=--time=00:20:00 > "$tmp/submit.json"
/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['cases'] == 15 and j['pending'] == 15 and j['array'] == '0-14' and j['array_job_id'] and j['summary_job_id'], j" "$tmp/submit.json" \
  && ok "--slurm --submit: 15 tasks, array 0-14, the array and the summary job submitted" || bad "submit JSON: $(cat "$tmp/submit.json")"
wait_idle && ok "the array and the summary ran" || bad "the jobs did not finish"
cmp -s "$tmp/local/table8.csv" "$tmp/cluster/table8.csv" && ok "table8.csv: the cluster's (1 thread per task) equals the local campaign's (2 threads) byte for byte" || bad "table8.csv differs"
/usr/bin/python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['threads'] == 1" "$tmp/cluster/runs/air_beta45_seed1.json" \
  && ok "the cluster's tasks ran on 1 thread" || bad "a cluster task's thread count"
cmp -s "$tmp/local/table8.md" "$tmp/cluster/table8.md" && ok "table8.md equal byte for byte" || bad "table8.md differs"
gen=$(cat "$tmp"/cluster/slurm/logs/case_*.out | /usr/bin/python3 -c "import json,sys; print(sum(json.loads(l)['samples_generated'] for l in sys.stdin if l.startswith('{')))")
[ "$gen" = 1 ] && ok "one genesis for the seed across the 15 tasks" || bad "samples generated by the tasks: $gen (want 1)"
# a partial array: two runs lost; --slurm again lists only them, and the resumed array restores the tables
rm "$tmp/cluster/runs/pH3_beta75_seed1.json" "$tmp/cluster/runs/air_beta105_seed1.json" "$tmp/cluster/table8.csv"
"$BIN" campaign --matrix table7 --seeds 1 --out "$tmp/cluster" --quiet "${SMALL[@]}" --slurm --submit > "$tmp/resume.json"
/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['pending'] == 2 and ',' in j['array'], j" "$tmp/resume.json" \
  && ok "resume: --slurm lists the 2 pending tasks ($(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['array'])" "$tmp/resume.json"))" \
  || bad "resume JSON: $(cat "$tmp/resume.json")"
wait_idle || bad "the resumed jobs did not finish"
cmp -s "$tmp/local/table8.csv" "$tmp/cluster/table8.csv" && ok "resumed: table8.csv equal byte for byte again" || bad "resumed table8.csv differs"
# bad input: no shell line is built from an option
"$BIN" campaign --matrix table7 --seeds 1 --out "$tmp/bad" --quiet --slurm --sbatch-option="$(printf -- '--time=1\nrm -rf /')" > "$tmp/bad.out" 2> "$tmp/bad.err" \
  && bad "an option with a newline was accepted" || { grep -q "control characters" "$tmp/bad.err" && ok "an --sbatch-option with a newline is refused (exit 2)" || bad "bad option: $(cat "$tmp/bad.err")"; }
exit $fail
