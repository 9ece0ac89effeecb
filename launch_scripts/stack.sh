# Starting SUMO + traci_bridge pairs from a launch script (source it after lib.sh; needs bash).
#
# Supervision (on unless LC_SUPERVISE=0): SUMO and the bridge each run under launch_scripts/supervise.sh,
# which restarts a process that dies with the same command, so on the same port (the agent keeps its
# --bridge address; the bridge reconnects to a restarted SUMO on the next reset). Their lines go to the
# console and LOGDIR/supervisor.log; the running pids are in LOGDIR/sumo.pid and LOGDIR/bridge.pid.
# Hangs: the bridge rewrites LOGDIR/bridge.heartbeat twice a second with what it is doing. Its supervisor
# kills (SIGKILL) and restarts a bridge whose heartbeat stops; SUMO's supervisor kills and restarts a SUMO
# whose bridge reports a TraCI call unanswered past its limit (or a refused reconnection while SUMO runs).
# Environment:
#   LC_SUPERVISE=0                          start SUMO and the bridge without supervisors
#   LC_SUPERVISE_MAX_RESTARTS_PER_MIN=6     a process that needs more restarts within 60 s is given up
#   LC_SUMO_RECONNECT_TIMEOUT_S=60          how long the bridge's next reset waits for a restarted SUMO
#   LC_BRIDGE_HANG_TIMEOUT_S=5              a bridge without a heartbeat this long is hung (0: no hang checks)
#   LC_SUMO_CALL_LIMIT_S=5                  a TraCI call (step, query) unanswered this long: SUMO is hung
#   LC_SUMO_LOAD_LIMIT_S=30                 the same for a reset's load and its first step
#   LC_SUMO_CONNECT_LIMIT_S=20              a running SUMO refusing the bridge's reconnection this long is hung
#                                           (the three SUMO limits are 0, off, with GUI=1: a paused sumo-gui
#                                           holds TraCI calls as long as it is paused; 0 turns one off)
#   LC_GUI_DELAY_MS=100                     sumo-gui's --delay (the scripts' --gui-delay). SUMO 1.15 waits
#                                           this many ms per simulated second, so 10 ms per 0.1 s step at
#                                           100 (10x real time); 1000 plays in real time, 0 as fast as it draws
#
# SUMO options given to a launch script (after --) go on SUMO's command line and to the bridge as
# --sumo-arg, so they hold on every reset's load (every episode), not only the first. With GUI=1 the
# bridge also gets --gui-view (its view follows the ego) and sumo-gui's --delay on every load.

# lc_gui_delay_ms: prints sumo-gui's --delay, ms per simulated second (LC_GUI_DELAY_MS, default 100); exits
# naming a bad value.
lc_gui_delay_ms() {
  local delay="${LC_GUI_DELAY_MS:-100}"
  [[ "$delay" =~ ^[0-9]+(\.[0-9]+)?$ ]] || lc_die "--gui-delay must be a number of milliseconds >= 0, got '$delay'"
  echo "$delay"
}

# lc_sumo_setup GUI SUMO_ARGS_NAME: sets lc_sumo_binary (sumo, or sumo-gui when GUI=1), lc_sumo_gui_args
# (sumo-gui's own command-line options: --start, --quit-on-end, --delay) and lc_bridge_load_args (what the
# bridge needs so every load keeps the same options: --sumo-arg=OPT for each element of the array named
# SUMO_ARGS_NAME and, when GUI=1, for the delay, plus --gui-view).
lc_sumo_setup() {
  local gui="$1"
  local -n user_sumo_args="$2"
  local opt delay
  lc_sumo_binary=sumo
  lc_sumo_gui_args=()
  lc_bridge_load_args=()
  if [ "$gui" = 1 ]; then
    delay="$(lc_gui_delay_ms)" || exit 1
    lc_sumo_binary=sumo-gui
    lc_sumo_gui_args=(--start true --quit-on-end true --delay "$delay")
    lc_bridge_load_args=(--gui-view "--sumo-arg=--delay" "--sumo-arg=$delay")
  fi
  for opt in "${user_sumo_args[@]}"; do lc_bridge_load_args+=("--sumo-arg=$opt"); done
}

# lc_start_stack_process SUPERVISE LOGDIR KEY NAME PORT MAX_RESTARTS HANG_ARGS_NAME CMD...: starts CMD (under
# supervise.sh when SUPERVISE=1, with the supervisor options in the array named HANG_ARGS_NAME), output to
# LOGDIR/KEY.log, the running pid in LOGDIR/KEY.pid; sets lc_last_pid.
lc_start_stack_process() {
  local supervise="$1" logs="$2" key="$3" name="$4" port="$5" max_restarts="$6"
  local -n hang_args="$7"
  shift 7
  if [ "$supervise" = 1 ]; then
    : >"$logs/$key.log"
    lc_start "" "$lc_root/launch_scripts/supervise.sh" --name "$name" --port "$port" \
      --log "$logs/$key.log" --supervisor-log "$logs/supervisor.log" --pid-file "$logs/$key.pid" \
      --max-restarts-per-min "$max_restarts" "${hang_args[@]}" -- "$@"
  else
    lc_start "$logs/$key.log" "$@"
    echo "$lc_last_pid" >"$logs/$key.pid"
  fi
}

# lc_start_stack LOGDIR GUI BRIDGE_ARGS_NAME SUMO_ARGS_NAME [SUMO_PORT BRIDGE_PORT]: starts sumo (sumo-gui when
# GUI=1) on a TraCI port and a bridge on a port (free ones unless given; given ones must be free), waits for
# both to listen, and sets lc_stack_bridge_port. BRIDGE_ARGS_NAME / SUMO_ARGS_NAME name arrays of extra
# arguments. Both processes are stopped on exit. Checks first (SUMO installed, scenario present, bridge
# built, settings valid, ports free) and exits with one line naming the problem before anything is started.
lc_start_stack() {
  local logs="$1" gui="$2"
  local -n extra_bridge_args="$3"
  local -n extra_sumo_args="$4"
  local want_sumo_port="${5:-}" want_bridge_port="${6:-}"
  local sumo_port bridge_port sumo_binary gui_args sumo_pid bridge_pid load_args
  local sumocfg="$lc_root/sumo_net/lane_change.sumocfg"
  local bridge_bin
  local supervise="${LC_SUPERVISE:-1}"
  local max_restarts="${LC_SUPERVISE_MAX_RESTARTS_PER_MIN:-6}"
  local reconnect_s="${LC_SUMO_RECONNECT_TIMEOUT_S:-60}"
  local hang_timeout_s="${LC_BRIDGE_HANG_TIMEOUT_S:-5}"
  local sumo_limit_default=(5 30 20)
  [ "$gui" = 0 ] || sumo_limit_default=(0 0 0)
  local call_limit_s="${LC_SUMO_CALL_LIMIT_S:-${sumo_limit_default[0]}}"
  local load_limit_s="${LC_SUMO_LOAD_LIMIT_S:-${sumo_limit_default[1]}}"
  local connect_limit_s="${LC_SUMO_CONNECT_LIMIT_S:-${sumo_limit_default[2]}}"
  local pair
  for pair in "LC_BRIDGE_HANG_TIMEOUT_S=$hang_timeout_s" "LC_SUMO_CALL_LIMIT_S=$call_limit_s" \
    "LC_SUMO_LOAD_LIMIT_S=$load_limit_s" "LC_SUMO_CONNECT_LIMIT_S=$connect_limit_s"; do
    [[ "${pair#*=}" =~ ^[0-9]+(\.[0-9]+)?$ ]] || lc_die "${pair%%=*} must be a number of seconds (0: off), got '${pair#*=}'"
  done
  bridge_bin="$(lc_build_dir)/bin/traci_bridge"
  [ "$gui" = 0 ] || lc_require_display
  lc_sumo_setup "$gui" "$4"
  sumo_binary="$lc_sumo_binary"
  gui_args=("${lc_sumo_gui_args[@]}")
  load_args=("${lc_bridge_load_args[@]}")
  lc_require_sumo "$sumo_binary"
  lc_require_file "$sumocfg" "scenario config"
  [ -x "$bridge_bin" ] || lc_die "traci_bridge is not built ($bridge_bin missing): run launch_scripts/build.sh"
  local check
  local limit_args=(--sumo-call-limit-s "$call_limit_s" --sumo-load-limit-s "$load_limit_s"
    --sumo-connect-limit-s "$connect_limit_s")
  if ! check="$("$bridge_bin" "${limit_args[@]}" "${load_args[@]}" "${extra_bridge_args[@]}" --check-args 2>&1 >/dev/null)"; then
    lc_die "bad traci_bridge argument: $(echo "$check" | head -1) (see $bridge_bin --help; a build older than the launch scripts lacks their options: launch_scripts/build.sh)"
  fi
  case "$supervise" in 0|1) ;; *) lc_die "LC_SUPERVISE must be 0 or 1, got '$supervise'" ;; esac
  [[ "$max_restarts" =~ ^[1-9][0-9]*$ ]] ||
    lc_die "LC_SUPERVISE_MAX_RESTARTS_PER_MIN must be a whole number >= 1, got '$max_restarts'"
  [[ "$reconnect_s" =~ ^[0-9]+(\.[0-9]+)?$ ]] ||
    lc_die "LC_SUMO_RECONNECT_TIMEOUT_S must be a number of seconds, got '$reconnect_s'"
  local port
  for port in "$want_sumo_port" "$want_bridge_port"; do
    [ -z "$port" ] || lc_valid_port "$port" || lc_die "a port must be a TCP port 1..65535, got '$port'"
  done
  [ -z "$want_sumo_port" ] || [ "$want_sumo_port" != "$want_bridge_port" ] ||
    lc_die "the bridge and SUMO's TraCI server cannot share port $want_sumo_port: give the bridge another port"
  [ -z "$want_sumo_port" ] || lc_require_free_port "$want_sumo_port" "SUMO's TraCI server"
  [ -z "$want_bridge_port" ] || lc_require_free_port "$want_bridge_port" "the bridge"
  mkdir -p "$logs"
  # Hang checks: the bridge's heartbeat file, read by both supervisors (none without supervisors).
  local heartbeat="$logs/bridge.heartbeat" sumo_hang_args=() bridge_hang_args=() heartbeat_args=()
  if [ "$supervise" = 1 ] && [[ ! "$hang_timeout_s" =~ ^0+(\.0*)?$ ]]; then
    rm -f "$heartbeat"
    heartbeat_args=(--heartbeat-file "$heartbeat")
    sumo_hang_args=(--client-heartbeat-file "$heartbeat" --heartbeat-timeout-s "$hang_timeout_s")
    bridge_hang_args=(--heartbeat-file "$heartbeat" --heartbeat-timeout-s "$hang_timeout_s")
  fi
  sumo_port="${want_sumo_port:-$(lc_free_port)}"
  local sumo_cmd=("$sumo_binary" -c "$sumocfg" --remote-port "$sumo_port" "${gui_args[@]}" "${extra_sumo_args[@]}")
  lc_start_stack_process "$supervise" "$logs" sumo "$sumo_binary" "$sumo_port" "$max_restarts" sumo_hang_args \
    "${sumo_cmd[@]}"
  sumo_pid=$lc_last_pid
  lc_wait_listening "$sumo_port" "$sumo_pid" 30 "$sumo_binary" "$logs/sumo.log"
  bridge_port="${want_bridge_port:-$(lc_free_port)}"
  while [ "$bridge_port" = "$sumo_port" ]; do bridge_port="$(lc_free_port)"; done
  local bridge_cmd=("$bridge_bin" --sumo-port "$sumo_port" --port "$bridge_port" --work-dir "$logs/bridge_work"
    --sumo-log "$logs/sumo.log" --sumo-reconnect-timeout-s "$reconnect_s" "${heartbeat_args[@]}" "${limit_args[@]}"
    "${load_args[@]}" "${extra_bridge_args[@]}")
  lc_start_stack_process "$supervise" "$logs" bridge traci_bridge "$bridge_port" "$max_restarts" bridge_hang_args \
    "${bridge_cmd[@]}"
  bridge_pid=$lc_last_pid
  lc_wait_listening "$bridge_port" "$bridge_pid" 60 traci_bridge "$logs/bridge.log"
  if [ "$supervise" = 1 ]; then
    lc_log "$sumo_binary (TraCI port $sumo_port) + traci_bridge (port $bridge_port), supervised (supervisor pids $sumo_pid, $bridge_pid; $logs/supervisor.log); logs in $logs"
  else
    lc_log "$sumo_binary (pid $sumo_pid, TraCI port $sumo_port) + traci_bridge (pid $bridge_pid, port $bridge_port); logs in $logs"
  fi
  lc_stack_bridge_port="$bridge_port"
}

# lc_start_stacks N LOGPREFIX GUI BRIDGE_ARGS_NAME SUMO_ARGS_NAME: starts N pairs (logs in LOGPREFIX1..N)
# and sets the array lc_stack_bridge_flags to "--bridge 127.0.0.1:PORT" for each, for the agent.
lc_start_stacks() {
  local n="$1" prefix="$2" gui="$3" i
  lc_stack_bridge_flags=()
  for i in $(seq "$n"); do
    lc_start_stack "$prefix$i" "$gui" "$4" "$5"
    lc_stack_bridge_flags+=(--bridge "127.0.0.1:$lc_stack_bridge_port")
  done
}
