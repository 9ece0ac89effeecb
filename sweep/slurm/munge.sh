# shellcheck shell=bash
# The munge daemon Slurm authenticates with (source it after launch_scripts/lib.sh; needs bash). The system
# munged is used when one answers; otherwise it is started as Debian's munge service would start it, and its
# pid is recorded in the state directory so that stop ends only a munged that start started.

lcs_munge_key=/etc/munge/munge.key   # the system key (Debian's location)

# lcs_munge_answers: true when a credential made by munge decodes with unmunge (a working munged).
lcs_munge_answers() {
  munge -n 2>/dev/null | unmunge >/dev/null 2>&1
}

# lcs_ensure_munge DIR: makes munge work; records DIR/run/munged.pid when this call starts munged.
lcs_ensure_munge() {
  local dir="$1" pid i
  lcs_munge_answers && return 0
  mkdir -p "$dir/log" "$dir/run"
  command -v munged >/dev/null && command -v munge >/dev/null ||
    lc_die "munged not found: install the Debian package munge (launch_scripts/install_deps.sh)"
  pid="$(pgrep -x munged | head -1 || true)"
  [ -z "$pid" ] ||
    lc_die "munge is not working: munged (pid $pid) runs but 'munge -n | unmunge' fails ($(munge -n 2>&1 | unmunge 2>&1 | tail -1)); see /var/log/munge/munged.log"
  if [ ! -e "$lcs_munge_key" ]; then
    lc_log "creating the munge key $lcs_munge_key (1024 random bytes)"
    install -d -o munge -g munge -m 700 /etc/munge
    (umask 277 && dd if=/dev/urandom of="$lcs_munge_key" bs=1024 count=1 status=none)
    chown munge:munge "$lcs_munge_key"
    chmod 400 "$lcs_munge_key"
  fi
  install -d -o munge -g munge -m 755 /run/munge
  install -d -o munge -g munge -m 700 /var/log/munge
  install -d -o munge -g munge -m 711 /var/lib/munge
  runuser -u munge -- /usr/sbin/munged >"$dir/log/munged.out" 2>&1 </dev/null 9>&- ||
    lc_die "munge is not working: munged did not start: $(tail -n 3 "$dir/log/munged.out" | tr '\n' ' ')"
  for ((i = 0; i < 50; i++)); do
    lcs_munge_answers && break
    sleep 0.1
  done
  lcs_munge_answers || lc_die "munge is not working: munged started but 'munge -n | unmunge' fails; see /var/log/munge/munged.log"
  pid="$(cat /run/munge/munged.pid 2>/dev/null || true)"
  [ -n "$pid" ] && echo "$pid" >"$dir/run/munged.pid"
  lc_log "started munged (pid ${pid:-unknown})"
}

# lcs_stop_munge DIR: stops the munged recorded in DIR/run/munged.pid, unless another Slurm daemon (not of
# this cluster) still needs it.
lcs_stop_munge() {
  local dir="$1" pid others
  [ -f "$dir/run/munged.pid" ] || return 0
  pid="$(cat "$dir/run/munged.pid")"
  if [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = munged ]; then
    others="$(pgrep -x 'slurm(ctld|d)' | tr '\n' ' ' || true)"
    if [ -n "$others" ]; then
      lc_log "leaving munged (pid $pid) running: other Slurm daemons use it (pids $others)"
      return 0
    fi
    lc_stop_pid "$pid" 5
    lc_log "stopped munged (pid $pid)"
  fi
  rm -f "$dir/run/munged.pid"
}
