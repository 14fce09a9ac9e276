#!/usr/bin/env bash
# start-slurm.sh - bring up a throw-away single-node SLURM cluster on this
# machine (Debian 12, root, no systemd), for jetsweep's SLURM tests (label slurm; the
# CTest fixture starts it before them and stop-slurm.sh tears it down after).
# A cluster left over from an interrupted test run under the same root is stopped first, not
# refused. Where it cannot run (not root) it exits 77: CTest counts it skipped. Everything lives under $SLURM_CI_ROOT
# (default /tmp/slurm-ci); nothing in /etc is modified.
#
# After it returns 0:   export SLURM_CONF=$SLURM_CI_ROOT/etc/slurm.conf
# (the script prints that line; sinfo/sbatch/squeue/scontrol need it).
#
# Env knobs:
#   SLURM_CI_ROOT   state/log/pid/config dir            (default /tmp/slurm-ci)
#   SLURM_CI_PORT   slurmctld port; slurmd uses +1      (default 6817)
#   SLURM_CI_INSTALL=0   do not apt-get install missing packages
#   SLURM_CI_TIMEOUT     seconds to wait for the node to become idle (default 60)
set -euo pipefail

ROOT=${SLURM_CI_ROOT:-/tmp/slurm-ci}
PORT=${SLURM_CI_PORT:-6817}
DPORT=$((PORT + 1))
TIMEOUT=${SLURM_CI_TIMEOUT:-60}
T0=$(date +%s.%N)
rm -f "$ROOT/ready"  # written last, once the node is idle: the tests run only then

log() { printf '[start-slurm %6.2fs] %s\n' "$(awk -v a="$(date +%s.%N)" -v b="$T0" 'BEGIN{print a-b}')" "$*"; }
die() { log "ERROR: $*"; exit 1; }
skip() { log "SKIPPED: $*; the SLURM tests skip too"; exit 77; }

[ "$(id -u)" = 0 ] || skip "not root (the test cluster runs SlurmUser=root, munged via runuser)"

# ---------------------------------------------------------------- packages
need_pkgs=()
for b in /usr/sbin/slurmctld:slurmctld /usr/sbin/slurmd:slurmd /usr/bin/sbatch:slurm-client \
         /usr/sbin/munged:munge /usr/bin/bc:bc; do
  [ -x "${b%%:*}" ] || need_pkgs+=("${b##*:}")
done
if [ ${#need_pkgs[@]} -gt 0 ]; then
  [ "${SLURM_CI_INSTALL:-1}" = 1 ] || skip "missing packages: ${need_pkgs[*]} (SLURM_CI_INSTALL=0)"
  echo "[start-slurm] installing: ${need_pkgs[*]}"
  export DEBIAN_FRONTEND=noninteractive
  # policy-rc.d on these machines denies service start during install; fine,
  # we start everything by hand below.
  { apt-get update -qq && apt-get install -y -qq --no-install-recommends \
      slurm-wlm slurmctld slurmd slurm-client munge bc; } >/tmp/start-slurm-apt.log 2>&1 \
    || { tail -20 /tmp/start-slurm-apt.log >&2; exit 1; }
  T0=$(date +%s.%N)   # report start-up time separately from install time
fi
id munge >/dev/null 2>&1 || die "user 'munge' missing (munge package postinst failed?)"

# ---------------------------------------------------------------- a leftover of ours: stop it
if ls "$ROOT"/run/*.pid >/dev/null 2>&1; then
  log "a cluster under $ROOT is still up (an interrupted test run?): stopping it first"
  SLURM_CI_ROOT=$ROOT bash "$(dirname "$0")/stop-slurm.sh" || true
fi
# ---------------------------------------------------------------- refuse double start
for p in munged slurmctld slurmd; do
  f=$ROOT/run/$p.pid
  if [ -s "$f" ] && kill -0 "$(cat "$f")" 2>/dev/null; then
    die "$p already running (pid $(cat "$f")); run stop-slurm.sh first"
  fi
done
for port in $PORT $DPORT; do
  if (exec 3<>/dev/tcp/127.0.0.1/$port) 2>/dev/null; then
    die "port $port already in use; set SLURM_CI_PORT to something else"
  fi
done

# ---------------------------------------------------------------- fresh dirs
rm -rf "$ROOT"
mkdir -p "$ROOT"/{etc,state,spool,log,run,munge}
chmod 755 "$ROOT"

# ---------------------------------------------------------------- munge
# Private key + socket so we neither depend on nor disturb /etc/munge or
# /run/munge.  munged insists on: key owned by its user, mode <= 0600, and
# key/socket dirs not writable by others.  --origin avoids the warning (and
# the null origin address) when the hostname does not resolve.
dd if=/dev/urandom of="$ROOT/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$ROOT/munge"
chmod 400 "$ROOT/munge/munge.key"
# socket dir must be searchable by slurm clients -> 0755, not group/other-writable
chmod 755 "$ROOT/munge"
MSOCK=$ROOT/munge/munge.socket.2
runuser -u munge -- /usr/sbin/munged \
  --key-file="$ROOT/munge/munge.key" \
  --socket="$MSOCK" \
  --pid-file="$ROOT/munge/munged.pid" \
  --log-file="$ROOT/munge/munged.log" \
  --seed-file="$ROOT/munge/munged.seed" \
  --num-threads=2 \
  --origin=127.0.0.1 \
  || die "munged failed: $(tail -5 "$ROOT/munge/munged.log" 2>/dev/null)"
for _ in $(seq 1 50); do [ -S "$MSOCK" ] && break; sleep 0.1; done
cp "$ROOT/munge/munged.pid" "$ROOT/run/munged.pid"
munge -S "$MSOCK" -n | unmunge -S "$MSOCK" >/dev/null || die "munge self-test failed"
log "munged up (pid $(cat "$ROOT/run/munged.pid"))"

# ---------------------------------------------------------------- slurm.conf
# Take the real hardware layout from slurmd -C so the node is not drained for
# "Low RealMemory"/"Low socket*core*thread count".
HW=$(/usr/sbin/slurmd -C | head -1 | tr ' ' '\n' | grep -E '^(CPUs|Boards|SocketsPerBoard|CoresPerSocket|ThreadsPerCore|RealMemory)=' | tr '\n' ' ')
[ -n "$HW" ] || die "slurmd -C gave nothing"

cat > "$ROOT/etc/slurm.conf" <<EOF
# generated by start-slurm.sh
ClusterName=ci
SlurmctldHost=localhost
SlurmctldPort=$PORT
SlurmdPort=$DPORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# socket=: private munged; cred_expire: requeued jobs wait this long before
# they may start again (default 120 s -> ~3 min per requeue in CI)
AuthInfo=socket=$MSOCK,cred_expire=10
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
# default sched_interval is 60 s: pending jobs whose BeginTime passed (e.g.
# after requeue) would wait up to a minute for the next full pass
SchedulerParameters=sched_interval=2,bf_interval=2
ReturnToService=2
StateSaveLocation=$ROOT/state
SlurmdSpoolDir=$ROOT/spool
SlurmctldPidFile=$ROOT/run/slurmctld.pid
SlurmdPidFile=$ROOT/run/slurmd.pid
SlurmctldLogFile=$ROOT/log/slurmctld.log
SlurmdLogFile=$ROOT/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
MailProg=/bin/true
KillWait=10
MinJobAge=300
NodeName=localhost NodeAddr=127.0.0.1 NodeHostname=localhost $HW State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$ROOT/etc/slurm.conf

# ---------------------------------------------------------------- daemons
# Both daemonise themselves and write their pid files (paths above).
/usr/sbin/slurmctld -f "$SLURM_CONF" || die "slurmctld failed: $(tail -5 "$ROOT/log/slurmctld.log" 2>/dev/null)"
# -N: node name from slurm.conf, so the machine's hostname does not matter
/usr/sbin/slurmd -f "$SLURM_CONF" -N localhost || die "slurmd failed: $(tail -5 "$ROOT/log/slurmd.log" 2>/dev/null)"
for _ in $(seq 1 50); do [ -s "$ROOT/run/slurmctld.pid" ] && [ -s "$ROOT/run/slurmd.pid" ] && break; sleep 0.1; done
log "slurmctld pid $(cat "$ROOT/run/slurmctld.pid"), slurmd pid $(cat "$ROOT/run/slurmd.pid")"

deadline=$(( $(date +%s) + TIMEOUT ))
state=""
while [ "$(date +%s)" -lt "$deadline" ]; do
  state=$(sinfo -h -n localhost -o %T 2>/dev/null || true)
  case "$state" in idle*) break ;; esac
  sleep 0.2
done
case "$state" in
  idle*) ;;
  *) sinfo -R 2>/dev/null || true
     tail -20 "$ROOT/log/slurmctld.log" "$ROOT/log/slurmd.log" >&2 || true
     die "node not idle after ${TIMEOUT}s (state='$state')" ;;
esac
log "cluster ready: $(sinfo -h -o '%P %a %D %T %N')"
touch "$ROOT/ready"
echo "export SLURM_CONF=$SLURM_CONF"
