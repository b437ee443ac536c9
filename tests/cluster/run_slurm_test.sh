#!/usr/bin/env bash
# shellcheck disable=SC2317  # cleanup, node_idle, ... are called via trap/wait_for
# End-to-end test of the workflow on a REAL single-node SLURM cluster.
#
#   bash tests/cluster/run_slurm_test.sh            # the project's Snakefile
#   bash tests/cluster/run_slurm_test.sh --demo     # tests/cluster/demo/ smoke test
#   bash tests/cluster/run_slurm_test.sh --configfile tests/workflow/other.yaml
#
# Needs root (installs Debian's slurmctld/slurmd/slurm-client/munge via apt
# if missing, starts munged/slurmctld/slurmd). What it does:
#   1. writes a slurm.conf for a localhost-only cluster into a temp folder,
#   2. starts munged (unless one already runs), slurmctld and slurmd and
#      waits until the node is idle; a trap stops exactly these daemons,
#   3. runs the workflow with `--profile profiles/slurm` in a copy of the
#      repo and checks that the expensive rule's jobs went through SLURM,
#   4. runs the same config locally (`--cores 2`) in another copy,
#   5. compares the result files of both runs (cmp, and dataset values bit
#      for bit via compare_results.py for HDF5/NetCDF files),
# and prints one PASS/FAIL line. The developer's results/ is never touched.
set -euo pipefail

# ---------------------------------------------------------------- knobs --
# Each can be overridden from the environment.
# Workflow config, relative to the repo root (or absolute).
CONFIG_FILE=${SLURM_TEST_CONFIG:-tests/workflow/tiny.yaml}
# Result files (relative to the workflow's working directory) that must be
# the same in the SLURM and the local run; space separated.
COMPARE_FILES=${SLURM_TEST_COMPARE_FILES:-results/areas.nc}
# Rule whose jobs must have been submitted to SLURM.
EXPECTED_RULE=${SLURM_TEST_EXPECTED_RULE:-area_map_chunk}
# Minimum number of SLURM jobs for EXPECTED_RULE. Default: the number of
# jobs of that rule in snakemake's own job stats for the run.
MIN_EXPECTED_JOBS=${SLURM_TEST_MIN_JOBS:-}
# Extra snakemake targets/flags for both runs (e.g. a target rule).
SNAKEMAKE_EXTRA_ARGS=${SLURM_TEST_SNAKEMAKE_ARGS:-}
# Time limits in seconds (the tiny study's SLURM run takes about 145 s on the
# 2-core machine: 17 jobs, each paying SLURM's scheduling and numba's cache load).
SLURM_RUN_TIMEOUT=${SLURM_TEST_SLURM_TIMEOUT:-420}
LOCAL_RUN_TIMEOUT=${SLURM_TEST_LOCAL_TIMEOUT:-300}
DAEMON_START_TIMEOUT=${SLURM_TEST_DAEMON_TIMEOUT:-60}
# How the plugin polls job states. squeue: this cluster has no accounting,
# so the plugin's default, sacct, never sees the jobs.
STATUS_COMMAND=${SLURM_TEST_STATUS_COMMAND:-squeue}
# First job status check after this many seconds (plugin default: 40).
FIRST_STATUS_CHECK=${SLURM_TEST_FIRST_STATUS_CHECK:-5}
# Seconds SLURM keeps finished jobs visible to squeue. Must be >= 3x
# FIRST_STATUS_CHECK (else the plugin falls back to sacct) and long enough
# for the post-run job check below; the whole test stays under 5 minutes.
MIN_JOB_AGE=${SLURM_TEST_MIN_JOB_AGE:-300}
# Test cluster: partition name and ports (non-default ports so that a
# SLURM already installed on the machine is not disturbed).
PARTITION=${SLURM_TEST_PARTITION:-snaketest}
SLURMCTLD_PORT=${SLURM_TEST_SLURMCTLD_PORT:-16817}
SLURMD_PORT=${SLURM_TEST_SLURMD_PORT:-16818}
# Set to 1 to keep the temp folder (logs, both runs) for debugging.
KEEP_TMP=${SLURM_TEST_KEEP_TMP:-0}

# --------------------------------------------------------------- setup --
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO_ROOT=$(cd "$HERE/../.." && pwd)
DEMO=0

usage() { sed -n '3,8p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
    case $1 in
        --demo) DEMO=1 ;;
        --configfile) CONFIG_FILE=$2; shift ;;
        --configfile=*) CONFIG_FILE=${1#*=} ;;
        --keep-tmp) KEEP_TMP=1 ;;
        -h | --help) usage; exit 0 ;;
        *) echo "unknown argument: $1" >&2; usage >&2; exit 2 ;;
    esac
    shift
done

START_TIME=$SECONDS
log() { printf '[slurm-test %3ds] %s\n' $((SECONDS - START_TIME)) "$*"; }
FAILURES=()
fail() { log "FAIL: $*"; FAILURES+=("$*"); }
LOGS_SHOWN=0
show_logs() {  # tails of the snakemake and daemon logs, once
    [ "$LOGS_SHOWN" = 0 ] && [ -n "${TMP:-}" ] && [ -d "$TMP/log" ] || return 0
    LOGS_SHOWN=1
    local f
    for f in "$TMP"/log/snakemake-*.log "$TMP"/log/slurmctld.log "$TMP"/log/slurmd.log \
        "$TMP"/log/munged.log; do
        [ -s "$f" ] || continue
        echo "----- last lines of $(basename "$f") -----"
        tail -n 30 "$f"
    done
}
PASS_MESSAGE=
SUMMARY_PRINTED=0
finish() {  # the one summary line; exits (the EXIT trap then cleans up)
    local elapsed=$((SECONDS - START_TIME))
    SUMMARY_PRINTED=1
    if [ ${#FAILURES[@]} -eq 0 ] && [ -n "$PASS_MESSAGE" ]; then
        echo "SLURM TEST PASS: $PASS_MESSAGE (${elapsed}s)"
        exit 0
    fi
    show_logs
    local joined
    joined=$(printf '%s; ' "${FAILURES[@]}")
    echo "SLURM TEST FAIL: ${joined%; } (${elapsed}s)"
    exit 1
}
die() { fail "$*"; finish; }

if [ "$(id -u)" -ne 0 ]; then
    die "run_slurm_test.sh must run as root (apt, munge, slurm daemons)"
fi

# snakemake and python (with h5py) from the repo's venv if there is one.
if [ -x "$REPO_ROOT/.venv/bin/snakemake" ]; then
    export PATH="$REPO_ROOT/.venv/bin:$PATH"
fi
for tool in snakemake python3 timeout; do
    command -v "$tool" >/dev/null || die "$tool not found"
done
python3 -c 'import h5py' || die "$(command -v python3) cannot import h5py"

# The workflow to test: the project's Snakefile, or the demo.
if [ "$DEMO" = 1 ]; then
    CONFIG_FILE=config.yaml
    log "demo mode: workflow tests/cluster/demo/"
else
    [ -f "$REPO_ROOT/Snakefile" ] ||
        die "no Snakefile at the repo root yet (use --demo for the smoke test)"
    # A relative config path is relative to the repo root, i.e. to each copy.
    case $CONFIG_FILE in /*) cfg=$CONFIG_FILE ;; *) cfg=$REPO_ROOT/$CONFIG_FILE ;; esac
    [ -f "$cfg" ] || die "config file $CONFIG_FILE not found"
fi
CONFIG_ARG=$CONFIG_FILE

# --------------------------------------------------- install SLURM/munge --
need_install=0
for tool in slurmctld slurmd sbatch squeue sinfo scontrol munged munge; do
    command -v "$tool" >/dev/null || need_install=1
done
if [ "$need_install" = 1 ]; then
    log "installing slurmctld slurmd slurm-client munge (apt)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends \
        slurmctld slurmd slurm-client munge >/dev/null
fi
log "$(slurmd -V), $(munged -V 2>&1 | cut -d" " -f1)"

# -------------------------------------------------------- temp folder --
TMP=$(mktemp -d -t slurm-test.XXXXXX)
mkdir -p "$TMP/state" "$TMP/spool" "$TMP/run" "$TMP/log"
STARTED_PIDS=()   # daemons this script started, stopped by the trap
SLURMCTLD_PID=
CHILD_PID=        # the running `timeout snakemake ...`, if any

alive() { [ -n "$1" ] && kill -0 "$1" 2>/dev/null; }

cleanup() {
    local rc=$?
    set +e
    trap - INT TERM
    if alive "$SLURMCTLD_PID"; then
        # Cancel what is left of our jobs while our slurmctld still runs
        # (timeouts: a client command retries for long if it cannot connect).
        timeout 10 scancel --quiet --full --user=root 2>/dev/null
        for _ in $(seq 20); do
            [ -z "$(timeout 5 squeue --noheader --states=PENDING,RUNNING,COMPLETING 2>/dev/null)" ] && break
            sleep 0.5
        done
    fi
    # Stop in reverse start order: slurmd, slurmctld, munged.
    local i pid
    for ((i = ${#STARTED_PIDS[@]} - 1; i >= 0; i--)); do
        pid=${STARTED_PIDS[i]}
        kill -TERM "$pid" 2>/dev/null || continue
        for _ in $(seq 50); do alive "$pid" || break; sleep 0.2; done
        kill -KILL "$pid" 2>/dev/null && log "daemon $pid had to be killed"
        wait "$pid" 2>/dev/null
    done
    # Last resort: job step daemons (slurmstepd) of our slurmd outlive it.
    # They are ours if they carry our SLURM_CONF (inherited from our slurmd).
    local env_file
    for env_file in /proc/[0-9]*/environ; do
        pid=${env_file#/proc/}; pid=${pid%/environ}
        [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = slurmstepd ] || continue
        if tr '\0' '\n' <"$env_file" 2>/dev/null | grep -qxF "SLURM_CONF=${SLURM_CONF:-unset}"; then
            kill -KILL "$pid" 2>/dev/null && log "killed leftover slurmstepd $pid"
        fi
    done
    if [ "$rc" -ne 0 ] && [ "$SUMMARY_PRINTED" = 0 ]; then
        show_logs
        echo "SLURM TEST FAIL: aborted (exit $rc) after $((SECONDS - START_TIME))s"
    fi
    if [ "$KEEP_TMP" = 1 ]; then
        log "kept temp folder $TMP"
    else
        rm -rf "$TMP"
    fi
    exit "$rc"
}
on_signal() {  # Ctrl-C / kill: stop snakemake with SIGINT (it ignores TERM)
    set +e
    trap - INT TERM
    if alive "$CHILD_PID"; then
        log "interrupted: stopping snakemake (SIGINT), it cancels its SLURM jobs"
        kill -INT "$CHILD_PID" 2>/dev/null
        for _ in $(seq 120); do alive "$CHILD_PID" || break; sleep 0.5; done
        kill -KILL "$CHILD_PID" 2>/dev/null
    fi
    exit "$1"
}
trap cleanup EXIT
trap 'on_signal 130' INT
trap 'on_signal 143' TERM

# run_snakemake LOG TIMEOUT DIR ARGS...: snakemake in DIR, bounded by
# `timeout` (SIGINT, as snakemake ignores SIGTERM; SIGKILL 30 s later).
# Runs in the background and is waited for, so that a signal to this
# script reaches on_signal at once. timeout puts snakemake into its own
# process group, so a terminal's Ctrl-C reaches it only through on_signal.
run_snakemake() {
    local logfile=$1 limit=$2 dir=$3 rc=0
    shift 3
    (cd "$dir" && exec timeout -s INT -k 30 "$limit" snakemake "$@") >"$logfile" 2>&1 &
    CHILD_PID=$!
    wait "$CHILD_PID" || rc=$?
    CHILD_PID=
    return "$rc"
}

# --------------------------------------------------------- slurm.conf --
# Hardware as slurmd sees it, e.g.
#   NodeName=vm CPUs=2 Boards=1 SocketsPerBoard=1 CoresPerSocket=2 ThreadsPerCore=1 RealMemory=24105
NODE_HW=$(slurmd -C | head -n 1 | tr ' ' '\n' |
    grep -E '^(CPUs|Boards|SocketsPerBoard|CoresPerSocket|ThreadsPerCore|RealMemory)=' |
    tr '\n' ' ' | sed 's/ $//')
case $NODE_HW in
    *CPUs=*RealMemory=*) ;;
    *) die "cannot parse 'slurmd -C': $(slurmd -C)" ;;
esac

export SLURM_CONF="$TMP/slurm.conf"   # read by sbatch/squeue/srun in snakemake's jobs
cat >"$SLURM_CONF" <<EOF
# Single-node, localhost-only test cluster written by run_slurm_test.sh
ClusterName=snaketest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$SLURMCTLD_PORT
SlurmdPort=$SLURMD_PORT
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=1000
EnforcePartLimits=ALL
ReturnToService=2
MinJobAge=$MIN_JOB_AGE
KillWait=5
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=60
StateSaveLocation=$TMP/state
SlurmdSpoolDir=$TMP/spool
SlurmctldPidFile=$TMP/run/slurmctld.pid
SlurmdPidFile=$TMP/run/slurmd.pid
SlurmctldLogFile=$TMP/log/slurmctld.log
SlurmdLogFile=$TMP/log/slurmd.log
SlurmctldDebug=info
MailProg=/bin/true
SlurmdDebug=info
NodeName=localhost NodeAddr=127.0.0.1 NodeHostname=localhost $NODE_HW State=UNKNOWN
PartitionName=$PARTITION Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
log "slurm.conf: node localhost $NODE_HW, partition $PARTITION"

# Pitfall: snakemake-executor-plugin-slurm-jobstep removes every SLURM_*
# variable, SLURM_CONF included, before the `srun` it runs inside each job,
# so that srun looks for /etc/slurm/slurm.conf (or DNS SRV records) and
# fails with "Could not establish a configuration source". Real clusters
# keep their config there (or run configless); this test cluster does not,
# so jobs find an srun first on PATH that puts SLURM_CONF back.
REAL_SRUN=$(command -v srun)
mkdir -p "$TMP/bin"
# shellcheck disable=SC2016  # $SLURM_CONF and $@ belong to the wrapper
printf '#!/bin/sh\nSLURM_CONF="${SLURM_CONF:-%s}" exec "%s" "$@"\n' \
    "$SLURM_CONF" "$REAL_SRUN" >"$TMP/bin/srun"
chmod +x "$TMP/bin/srun"
export PATH="$TMP/bin:$PATH"

# Snakemake's own SLURM detection must not see an outer SLURM job.
for var in $(compgen -e | grep '^SLURM_' || true); do
    [ "$var" = SLURM_CONF ] || unset "$var"
done

# ------------------------------------------------------------- daemons --
wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...
    local limit=$1 what=$2; shift 2
    local deadline=$((SECONDS + limit))
    until "$@" >/dev/null 2>&1; do
        [ $SECONDS -lt $deadline ] || die "$what not ready after ${limit}s"
        sleep 0.5
    done
}
munge_works() { munge -n </dev/null | unmunge >/dev/null; }

if munge_works 2>/dev/null; then
    log "munged already running: using it (and leaving it running)"
else
    mkdir -p /run/munge /var/log/munge /var/lib/munge /etc/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge /etc/munge
    chmod 0755 /run/munge
    if [ ! -s /etc/munge/munge.key ]; then
        log "creating /etc/munge/munge.key"
        if command -v mungekey >/dev/null; then
            mungekey --create --keyfile=/etc/munge/munge.key
        else
            dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
        fi
    fi
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
    # Daemons run in the foreground (-D, --foreground) so that $! is the
    # daemon itself (setsid and setpriv exec, no wrapper process), and in
    # their own session so that a Ctrl-C on the terminal does not kill them
    # before snakemake has cancelled its jobs.
    setsid setpriv --reuid=munge --regid=munge --init-groups \
        munged --foreground --force >"$TMP/log/munged.log" 2>&1 </dev/null &
    STARTED_PIDS+=($!)
    wait_for 20 munged munge_works
    log "started munged (pid ${STARTED_PIDS[-1]})"
fi

setsid slurmctld -D -i -f "$SLURM_CONF" >"$TMP/log/slurmctld.out" 2>&1 </dev/null &
SLURMCTLD_PID=$!
STARTED_PIDS+=($!)
log "started slurmctld (pid $!)"
wait_for "$DAEMON_START_TIMEOUT" slurmctld scontrol ping
setsid slurmd -D -N localhost -f "$SLURM_CONF" >"$TMP/log/slurmd.out" 2>&1 </dev/null &
STARTED_PIDS+=($!)
log "started slurmd (pid $!)"
node_idle() { [ "$(sinfo --noheader --nodes=localhost --format=%t)" = idle ]; }
wait_for "$DAEMON_START_TIMEOUT" "node localhost (idle in sinfo)" node_idle
log "node idle: $(sinfo --noheader --format='%P %D %c cpus %m MB %t')"

# ----------------------------------------------------- workflow copies --
# Each run works in its own copy (tracked + untracked-but-not-ignored
# files), so results/ and .snakemake/ of the developer stay untouched.
make_copy() {
    local dest=$1
    mkdir -p "$dest"
    if [ "$DEMO" = 1 ]; then
        cp -r "$HERE/demo/." "$dest/"
        cp -r "$REPO_ROOT/profiles" "$dest/"
    elif git -C "$REPO_ROOT" rev-parse --git-dir >/dev/null 2>&1; then
        (cd "$REPO_ROOT" && git ls-files -z --cached --others --exclude-standard |
            xargs -0 -r cp --parents -t "$dest" 2>/dev/null) || true
        # files deleted in the work tree but still in the index are skipped
    else
        (cd "$REPO_ROOT" && tar --exclude=./.venv --exclude=./.git \
            --exclude=./results --exclude=./.snakemake -cf - .) | tar -xf - -C "$dest"
    fi
}

SLURM_DIR="$TMP/run-slurm"
LOCAL_DIR="$TMP/run-local"
make_copy "$SLURM_DIR"
make_copy "$LOCAL_DIR"

# ----------------------------------------------------------- SLURM run --
# The profile as users run it, plus the test-cluster overlay: no SLURM
# accounting here, so job status must come from squeue (the default, sacct,
# never sees the jobs and the run would hang), and check early.
SLURM_LOG="$TMP/log/snakemake-slurm.log"
log "SLURM run: snakemake --profile profiles/slurm --configfile $CONFIG_ARG (timeout ${SLURM_RUN_TIMEOUT}s)"
slurm_rc=0
# shellcheck disable=SC2086  # SNAKEMAKE_EXTRA_ARGS is a word list
run_snakemake "$SLURM_LOG" "$SLURM_RUN_TIMEOUT" "$SLURM_DIR" \
    --profile profiles/slurm --configfile "$CONFIG_ARG" \
    --slurm-status-command "$STATUS_COMMAND" \
    --slurm-init-seconds-before-status-checks "$FIRST_STATUS_CHECK" \
    --slurm-logdir "$TMP/log/slurm-jobs" --slurm-keep-successful-logs \
    $SNAKEMAKE_EXTRA_ARGS || slurm_rc=$?
if [ "$slurm_rc" -eq 124 ] || [ "$slurm_rc" -eq 137 ]; then  # timeout's codes
    fail "SLURM run timed out after ${SLURM_RUN_TIMEOUT}s (see $(basename "$SLURM_LOG"))"
elif [ "$slurm_rc" -ne 0 ]; then
    fail "SLURM run exited with $slurm_rc (see $(basename "$SLURM_LOG"))"
fi
log "SLURM run finished (exit $slurm_rc)"

# Did the jobs really go through SLURM? The plugin logs
#   Job 3 has been submitted with SLURM jobid 12 (log: .../rule_area_map_chunk/...).
SUBMITTED=$(grep -E "has been submitted with SLURM jobid [0-9]+ .*/rule_${EXPECTED_RULE}/" \
    "$SLURM_LOG" || true)
N_SUBMITTED=$(printf '%s' "$SUBMITTED" | grep -c . || true)
N_ALL_SUBMITTED=$(grep -cE "has been submitted with SLURM jobid [0-9]+" "$SLURM_LOG" || true)
if [ -z "$MIN_EXPECTED_JOBS" ]; then
    # Snakemake's "Job stats" table: "<rule>   <count>"
    MIN_EXPECTED_JOBS=$(awk -v r="$EXPECTED_RULE" '$1 == r && $2 ~ /^[0-9]+$/ {print $2; exit}' "$SLURM_LOG")
    MIN_EXPECTED_JOBS=${MIN_EXPECTED_JOBS:-1}
fi
log "SLURM job ids: $N_SUBMITTED for rule $EXPECTED_RULE (expected >= $MIN_EXPECTED_JOBS), $N_ALL_SUBMITTED in total"
if [ "$N_SUBMITTED" -lt "$MIN_EXPECTED_JOBS" ]; then
    fail "only $N_SUBMITTED SLURM jobs of rule $EXPECTED_RULE, expected >= $MIN_EXPECTED_JOBS"
fi
# ... and SLURM itself knows them as completed.
for jobid in $(printf '%s\n' "$SUBMITTED" | sed -nE 's/.*SLURM jobid ([0-9]+).*/\1/p'); do
    state=$(squeue --noheader --states=all --jobs="$jobid" --format=%T 2>/dev/null || true)
    [ "$state" = COMPLETED ] || fail "SLURM job $jobid is '${state:-unknown}', not COMPLETED"
done

# ----------------------------------------------------------- local run --
if [ "$slurm_rc" -ne 0 ]; then
    log "skipping the local run and the comparison: the SLURM run failed"
    finish
fi
LOCAL_LOG="$TMP/log/snakemake-local.log"
log "local run: snakemake --profile profiles/local --cores 2 --configfile $CONFIG_ARG (timeout ${LOCAL_RUN_TIMEOUT}s)"
local_rc=0
# shellcheck disable=SC2086
run_snakemake "$LOCAL_LOG" "$LOCAL_RUN_TIMEOUT" "$LOCAL_DIR" \
    --profile profiles/local --cores 2 --configfile "$CONFIG_ARG" \
    $SNAKEMAKE_EXTRA_ARGS || local_rc=$?
log "local run finished (exit $local_rc)"
[ "$local_rc" -eq 0 ] || die "local run exited with $local_rc"

# ------------------------------------------------------------- compare --
for rel in $COMPARE_FILES; do
    a="$SLURM_DIR/$rel" b="$LOCAL_DIR/$rel"
    if [ ! -f "$a" ] || [ ! -f "$b" ]; then
        fail "$rel missing (SLURM run: $([ -f "$a" ] && echo ok || echo missing), local run: $([ -f "$b" ] && echo ok || echo missing))"
        continue
    fi
    if cmp -s "$a" "$b"; then
        log "$rel: byte-identical (cmp)"
        continue
    fi
    case $rel in
        *.nc | *.nc4 | *.h5 | *.hdf5)
            # HDF5/NetCDF embed timestamps: the values are what must match.
            if python3 "$HERE/compare_results.py" "$a" "$b"; then
                log "$rel: bytes differ (metadata such as timestamps), all datasets bit-identical"
            else
                fail "$rel: dataset values differ between SLURM and local run"
            fi
            ;;
        *) fail "$rel: differs between SLURM and local run (cmp)" ;;
    esac
done
PASS_MESSAGE="$N_SUBMITTED $EXPECTED_RULE jobs ran through SLURM, $COMPARE_FILES identical to the local run"
finish
