# shellcheck shell=bash
# Single-node Slurm for CI: a library to source (root, no systemd, no stdin needed).
#
#   source .ci/slurm.sh
#   slurm_up   WORK_DIR   # install slurm-wlm + munge with apt if missing, start munged,
#                         # slurmctld and slurmd for one node at 127.0.0.1, wait until it is idle
#   slurm_down WORK_DIR   # stop, by PID, what slurm_up started (munged only if it started it)
#
# slurm_up is idempotent: with the daemons of WORK_DIR already up it only checks the node.
# It writes /etc/slurm/slurm.conf (sbatch, sinfo... read it there); everything else (state,
# PID files, daemon and apt logs) lives under WORK_DIR. Both functions return non-zero on
# failure and never exit, so they are safe under `set -euo pipefail`; slurm_up stops what it
# started when it fails, but callers should still `trap 'slurm_down DIR' EXIT`.
#
# Environment (optional):
#   SLURM_APT_OPTS    apt-get install options (default: --no-install-recommends)
#   SLURM_EXTRA_CONF  lines appended to slurm.conf
#   SLURM_T0          $EPOCHREALTIME origin of slurm_ts timings (default: when sourced)

: "${SLURM_T0:=$EPOCHREALTIME}"
SLURM_CONF_TAG="# Written by hyperbeam .ci/slurm.sh"

# slurm_ts MESSAGE: "[  12.3s] MESSAGE", seconds since SLURM_T0.
slurm_ts() {
  awk -v a="$EPOCHREALTIME" -v b="$SLURM_T0" -v m="$*" 'BEGIN{printf "[%6.1fs] %s\n", a-b, m}'
}

# _slurm_pid PIDFILE NAME: print the PID in PIDFILE if that process is alive and is NAME
# (a stale PID file whose number was reused by another program does not count).
_slurm_pid() {
  local p c
  p=$(cat "$1" 2>/dev/null) || return 1
  [[ $p =~ ^[0-9]+$ ]] || return 1
  c=$(cat "/proc/$p/comm" 2>/dev/null) || return 1
  [ "$c" = "$2" ] || return 1
  printf '%s\n' "$p"
}

# _slurm_others NAME [PID]: print PIDs of running NAME processes other than PID.
_slurm_others() {
  local f p c
  for f in /proc/[0-9]*/comm; do
    c=$(cat "$f" 2>/dev/null) || continue
    [ "$c" = "$1" ] || continue
    p=${f#/proc/}; p=${p%/comm}
    [ "$p" = "${2:-}" ] || printf '%s ' "$p"
  done
}

_slurm_require_root() {
  if [ "$(id -u)" -ne 0 ]; then
    echo "$1: must run as root (it installs slurm-wlm/munge with apt, writes /etc/slurm/slurm.conf" \
      "and runs munged, slurmctld and slurmd without systemd); running as uid $(id -u)" >&2
    return 1
  fi
}

_slurm_apt_install() {   # _slurm_apt_install LOG
  local log=$1 opts
  read -ra opts <<<"${SLURM_APT_OPTS---no-install-recommends}"
  slurm_ts "installing slurm-wlm munge (apt log: $log)"
  if ! DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${opts[@]}" slurm-wlm munge \
      </dev/null >"$log" 2>&1; then
    # Package lists missing or stale: update once, then retry.
    if ! { DEBIAN_FRONTEND=noninteractive apt-get update -q </dev/null >>"$log" 2>&1 &&
           DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${opts[@]}" slurm-wlm munge \
             </dev/null >>"$log" 2>&1; }; then
      echo "slurm_up: apt-get install slurm-wlm munge failed; end of $log:" >&2
      tail -20 "$log" >&2
      return 1
    fi
  fi
  slurm_ts "installed: $(slurmctld -V)"
}

_slurm_munge_up() {      # _slurm_munge_up WORK
  local work=$1 m
  if [ ! -s /etc/munge/munge.key ]; then
    slurm_ts "creating munge key"
    mungekey --create --keyfile=/etc/munge/munge.key || return 1
  fi
  chown munge:munge /etc/munge/munge.key && chmod 0400 /etc/munge/munge.key || return 1
  install -d -o munge -g munge -m 0755 /run/munge || return 1   # normally made by systemd-tmpfiles
  install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge || return 1
  if m=$(_slurm_pid /run/munge/munged.pid munged); then
    slurm_ts "munged already running (pid $m)"
  else
    rm -f /run/munge/munged.pid /run/munge/munge.socket.2*
    # munged refuses to run as root; it forks into the background and writes its PID file.
    if ! runuser -u munge -- /usr/sbin/munged; then
      echo "slurm_up: munged failed to start; end of /var/log/munge/munged.log:" >&2
      tail -5 /var/log/munge/munged.log >&2 2>/dev/null || true
      return 1
    fi
    for _ in $(seq 50); do [ -S /run/munge/munge.socket.2 ] && break; sleep 0.1; done
    m=$(_slurm_pid /run/munge/munged.pid munged) || { echo "slurm_up: munged exited" >&2; return 1; }
    echo "$m" >"$work/munged.started"   # slurm_down stops munged only when this PID is ours
  fi
  if ! munge -n </dev/null | unmunge >/dev/null; then
    echo "slurm_up: munge round trip failed (munged pid $m)" >&2
    return 1
  fi
  slurm_ts "munge ok (pid $m)"
}

_slurm_write_conf() {    # _slurm_write_conf WORK
  local work=$1 host node_hw mem realmem
  host=$(hostname -s)
  # Node line from the hardware slurmd sees; RealMemory lowered by a margin so a slightly
  # different MemTotal at registration never drains the node.
  node_hw=$(slurmd -C | head -1 | sed -E 's/^NodeName=[^ ]+ //; s/ RealMemory=[0-9]+//') || return 1
  mem=$(free -m | awk '/^Mem:/{print $2}')
  if [ "$mem" -gt 2048 ]; then realmem=$((mem - 512)); else realmem=$((mem * 3 / 4)); fi
  mkdir -p /etc/slurm
  if [ -s /etc/slurm/slurm.conf ] && [[ $(head -1 /etc/slurm/slurm.conf) != "$SLURM_CONF_TAG"* ]]; then
    cp /etc/slurm/slurm.conf "$work/slurm.conf.orig"
    slurm_ts "saved the previous /etc/slurm/slurm.conf as $work/slurm.conf.orig"
  fi
  cat >/etc/slurm/slurm.conf <<CONF
$SLURM_CONF_TAG for WORK_DIR=$work
ClusterName=ci
SlurmctldHost=${host}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$work/state/ctld
SlurmdSpoolDir=$work/state/d
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
# start jobs ~1s sooner after submit/complete (default batch_sched_delay=3)
SchedulerParameters=batch_sched_delay=0
# sbatch --wait polls 2s,8s,32s,... unless MinJobAge/2 <= 2: MinJobAge=5 keeps it at 2s
MinJobAge=5
MailProg=/bin/true
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=${host} NodeAddr=127.0.0.1 ${node_hw} RealMemory=${realmem} State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
${SLURM_EXTRA_CONF:-}
CONF
  slurm_ts "wrote /etc/slurm/slurm.conf (NodeName=${host} ${node_hw} RealMemory=${realmem})"
}

# _slurm_wait_node WORK ACCEPT_REGEX TRIES: poll sinfo (only while both daemons live) until the
# node state matches; print the state reached.
_slurm_wait_node() {
  local work=$1 accept=$2 tries=$3 i f st=
  for i in $(seq "$tries"); do
    for f in slurmctld slurmd; do   # fail fast: sinfo blocks ~10s when slurmctld is down
      if [ "$i" -gt 4 ] && ! _slurm_pid "$work/$f.pid" "$f" >/dev/null; then
        echo "slurm_up: $f died; from $work/log/$f.log:" >&2
        grep -iE 'fatal|error' "$work/log/$f.log" 2>/dev/null | grep -vi pmix | tail -5 >&2 || true
        tail -5 "$work/log/$f.log" >&2 2>/dev/null || true
        return 1
      fi
    done
    st=$(timeout 5 sinfo -h -N -o '%T' 2>/dev/null | head -1) || st=
    [[ $st =~ ^($accept)$ ]] && { printf '%s\n' "$st"; return 0; }
    sleep 0.5
  done
  echo "slurm_up: node not ready after $tries polls: state '$st'" >&2
  timeout 5 sinfo -N -l >&2 || true
  tail -15 "$work"/log/slurmctld.log "$work"/log/slurmd.log >&2 2>/dev/null || true
  return 1
}

# _slurm_stop_daemons WORK: slurmctld and slurmd of WORK, by PID. scontrol only asked when the
# controller lives (it blocks ~50s retrying otherwise); SIGTERM, then SIGKILL after ~15s.
_slurm_stop_daemons() {
  local work=$1 pids=() p ctld alive=0
  ctld=$(_slurm_pid "$work/slurmctld.pid" slurmctld) && pids+=("$ctld") || ctld=
  p=$(_slurm_pid "$work/slurmd.pid" slurmd) && pids+=("$p")
  [ ${#pids[@]} -gt 0 ] || return 0
  if [ -n "$ctld" ] && timeout 10 scontrol shutdown >/dev/null 2>&1; then :; else
    kill -TERM "${pids[@]}" 2>/dev/null || true
  fi
  for _ in $(seq 150); do
    alive=0; for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && break; sleep 0.1
  done
  if [ $alive = 1 ]; then
    kill -KILL "${pids[@]}" 2>/dev/null || true
    for _ in $(seq 20); do
      alive=0; for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
      [ $alive = 0 ] && break; sleep 0.1
    done
  fi
  [ $alive = 0 ] || { echo "slurm_down: could not stop pids ${pids[*]}" >&2; return 1; }
  rm -f "$work/slurmctld.pid" "$work/slurmd.pid"
}

slurm_up() {
  local work=${1:?usage: slurm_up WORK_DIR} ctld d others st
  _slurm_require_root slurm_up || return 1
  mkdir -p "$work"/state/ctld "$work"/state/d "$work"/log || return 1
  work=$(cd "$work" && pwd) || return 1     # absolute: it goes into slurm.conf

  if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
     ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
    _slurm_apt_install "$work/log/apt.log" || return 1
  else
    slurm_ts "slurm already installed: $(slurmctld -V)"
  fi
  _slurm_munge_up "$work" || return 1

  ctld=$(_slurm_pid "$work/slurmctld.pid" slurmctld) || ctld=
  d=$(_slurm_pid "$work/slurmd.pid" slurmd) || d=
  if [ -n "$ctld" ] && [ -n "$d" ]; then
    st=$(_slurm_wait_node "$work" 'idle|mixed|allocated|completing' 20) || return 1
    slurm_ts "slurm already up (slurmctld $ctld, slurmd $d): node $st"
    return 0
  fi
  if [ -n "$ctld" ] || [ -n "$d" ]; then        # half up: restart both cleanly
    slurm_ts "only one slurm daemon of $work is running: restarting both"
    _slurm_stop_daemons "$work" || return 1
  fi
  others="$(_slurm_others slurmctld)$(_slurm_others slurmd)"
  if [ -n "$others" ]; then
    echo "slurm_up: slurmctld/slurmd already running (pids $others) but not started with" \
      "WORK_DIR=$work; stop them (or use their WORK_DIR) first" >&2
    return 1
  fi

  _slurm_write_conf "$work" || return 1
  # -c: start clean (drop saved jobs/state). Both daemonize.
  if ! slurmctld -c || ! slurmd; then
    echo "slurm_up: starting slurmctld/slurmd failed" >&2
    tail -5 "$work"/log/slurmctld.log "$work"/log/slurmd.log >&2 2>/dev/null || true
    _slurm_stop_daemons "$work" || true
    return 1
  fi
  if ! st=$(_slurm_wait_node "$work" idle 120); then
    _slurm_stop_daemons "$work" || true
    return 1
  fi
  slurm_ts "node idle: $(timeout 5 sinfo -h -N -o '%N %T cpus=%c mem=%mMB')"
}

slurm_down() {
  local work=${1:?usage: slurm_down WORK_DIR} m mine rc=0
  _slurm_require_root slurm_down || return 1
  [ -d "$work" ] || return 0
  _slurm_stop_daemons "$work" || rc=1
  if [ -s "$work/munged.started" ]; then        # only a munged that slurm_up started
    mine=$(cat "$work/munged.started")
    if m=$(_slurm_pid /run/munge/munged.pid munged) && [ "$m" = "$mine" ]; then
      kill "$m" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$m" 2>/dev/null || break; sleep 0.1; done
      kill -0 "$m" 2>/dev/null && { echo "slurm_down: munged $m still running" >&2; rc=1; }
    fi
    [ $rc = 1 ] || rm -f "$work/munged.started"
  fi
  [ $rc = 0 ] && slurm_ts "slurm stopped"
  return $rc
}
