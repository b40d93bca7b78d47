#!/usr/bin/env bash
# A single-node Slurm on 127.0.0.1 (Debian's slurmctld, slurmd, munge; temporary config, state and
# key in a scratch directory) runs the job-array script that `python3 -m evade.sweep slurm`
# generates for the tiny test space (tests/python_sweep/tiny_space.json): 2 array tasks = 2
# sweep workers on one SQLite study; then the sweep report. Everything started here is stopped
# at the end, also on failure. Needs root (slurmd launches the tasks) and a built evade.
#
#   BUILD_DIR=build scripts/test_slurm.sh      # or EVADE_BIN=PATH; about a minute on 2 cores
#
# Not in CTest: it needs root and three daemons, and takes a minute; run it by hand (docs/sweeps.md).
set -euo pipefail
cd "$(dirname "$0")/.."
SRC=$PWD
BUILD=${BUILD_DIR:-build}
[[ $BUILD == /* ]] || BUILD=$SRC/$BUILD
EVADE=${EVADE_BIN:-$BUILD/bin/evade}
PY=/usr/bin/python3
die() { echo "test_slurm: error: $*" >&2; exit 2; }
[[ $(id -u) -eq 0 ]] || die "needs root (slurmd runs the tasks as the submitting user via root)"
[[ -x $EVADE ]] || die "no $EVADE: build first (BUILD_DIR=$BUILD)"
for t in slurmctld slurmd munged sbatch squeue sacct; do
  command -v "$t" >/dev/null || [[ $t == sacct ]] || die "$t missing: scripts/setup.sh installs slurmctld slurmd munge"
done

TMP=$(mktemp -d /tmp/evade_test_slurm.XXXXXX)
chmod 755 "$TMP"
PIDS=()
cleanup() {
  local rc=$?
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null || true; done
  if [[ $rc -ne 0 ]]; then
    echo "--- slurmctld.log (tail)"; tail -n 20 "$TMP/slurmctld.log" 2>/dev/null || true
    echo "--- slurmd.log (tail)"; tail -n 20 "$TMP/slurmd.log" 2>/dev/null || true
  fi
  rm -rf "$TMP"
  exit $rc
}
trap cleanup EXIT

free_port() { $PY -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
NODE=$(hostname -s)

# munge: our own daemon, key and socket
mkdir -p "$TMP/munge"
chmod 700 "$TMP/munge"
dd if=/dev/urandom of="$TMP/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$TMP/munge/munge.key"
munged --force --key-file="$TMP/munge/munge.key" --socket="$TMP/munge/munge.socket" \
  --pid-file="$TMP/munge/munged.pid" --log-file="$TMP/munge/munged.log" \
  --seed-file="$TMP/munge/munged.seed" --foreground 2>/dev/null &
PIDS+=($!)
for _ in $(seq 50); do [[ -S $TMP/munge/munge.socket ]] && break; sleep 0.1; done
[[ -S $TMP/munge/munge.socket ]] || die "munged did not start"

mkdir -p "$TMP/state" "$TMP/spool"
cat > "$TMP/slurm.conf" <<CONF
ClusterName=evadetest
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$TMP/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$TMP/state
SlurmdSpoolDir=$TMP/spool
SlurmctldPidFile=$TMP/slurmctld.pid
SlurmdPidFile=$TMP/slurmd.pid
SlurmctldLogFile=$TMP/slurmctld.log
SlurmdLogFile=$TMP/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$TMP/slurm.conf
# -D: in the foreground (so that the PIDs are ours to stop); their output is in the log files
slurmctld -D -i -f "$SLURM_CONF" >/dev/null 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" -N "$NODE" >/dev/null 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do
  sinfo -h -o %T 2>/dev/null | grep -qE '^idle' && break
  sleep 0.2
done
sinfo -h -o %T | grep -qE '^idle' || die "the node did not come up: $(sinfo 2>&1)"
echo "test_slurm: slurm $(sinfo -V | cut -d' ' -f2) up on $NODE (127.0.0.1): $(sinfo -h -o '%P %D %c %T')"

# the study and the generated array script: 2 tasks, 1 CPU each
export PYTHONDONTWRITEBYTECODE=1
PKG=$TMP/pkg
mkdir -p "$PKG/evade"
echo '"""evade.sweep alone (test_slurm.sh)."""' > "$PKG/evade/__init__.py"
ln -s "$SRC/python/evade/sweep" "$PKG/evade/sweep"
sweep() { PYTHONPATH=$PKG $PY -m evade.sweep "$@"; }
DB=$TMP/sweeps.db
sweep create --study slurm_tiny --storage "$DB" --space tests/python_sweep/tiny_space.json \
  --runs-dir "$TMP/runs" --workdir "$SRC" --heartbeat-interval 2 --grace-period 6 --evade "$EVADE"
sweep slurm --study slurm_tiny --storage "$DB" --array 2 --cpus 1 --time 00:10:00 \
  --evade "$EVADE" > "$TMP/job.sh"
echo "--- generated job script"
cat "$TMP/job.sh"
echo "--- sbatch --wait"
t0=$(date +%s)
sbatch --wait "$TMP/job.sh"
echo "test_slurm: the array finished in $(($(date +%s) - t0)) s"
for f in "$TMP"/runs/slurm/*.out; do
  echo "--- $(basename "$f") (tail)"
  tail -n 4 "$f"
done
echo "--- report"
sweep report --study slurm_tiny --storage "$DB" | tee "$TMP/report.txt"
# both tasks ran trials, and the budget of 4 finished
grep -q "4 complete" "$TMP/report.txt" || die "the study did not finish its 4 trials"
n_workers=$(grep -ho "worker\[[0-9]*\]" "$TMP"/runs/slurm/*.out | sort -u | wc -l)
[[ $n_workers -eq 2 ]] || die "expected 2 workers in the task outputs, found $n_workers"
echo "test_slurm: OK (2 array tasks, 4 trials complete)"
