# Starting SUMO + traci_bridge pairs from a launch script (source it after lib.sh; needs bash).

# lc_start_stack LOGDIR GUI BRIDGE_ARGS_NAME SUMO_ARGS_NAME: starts sumo (sumo-gui when GUI=1) on a free
# TraCI port and a bridge on a free port, waits for both to listen, and sets lc_stack_bridge_port.
# BRIDGE_ARGS_NAME / SUMO_ARGS_NAME name arrays of extra arguments. Both processes are stopped on exit.
lc_start_stack() {
  local logs="$1" gui="$2"
  local -n extra_bridge_args="$3"
  local -n extra_sumo_args="$4"
  local sumo_port bridge_port sumo_binary=sumo gui_args=()
  mkdir -p "$logs"
  sumo_port="$(lc_free_port)"
  if [ "$gui" = 1 ]; then sumo_binary=sumo-gui; gui_args=(--start true --quit-on-end true); fi
  lc_start "$logs/sumo.log" "$sumo_binary" -c "$lc_root/sumo_net/lane_change.sumocfg" --remote-port "$sumo_port" \
    "${gui_args[@]}" "${extra_sumo_args[@]}"
  local sumo_pid=$lc_last_pid
  lc_wait_listening "$sumo_port" "$sumo_pid" 30 "$sumo_binary"
  bridge_port="$(lc_free_port)"
  while [ "$bridge_port" = "$sumo_port" ]; do bridge_port="$(lc_free_port)"; done
  lc_start "$logs/bridge.log" "$(lc_build_dir)/bin/traci_bridge" --sumo-port "$sumo_port" --port "$bridge_port" \
    --work-dir "$logs/bridge_work" "${extra_bridge_args[@]}"
  local bridge_pid=$lc_last_pid
  lc_wait_listening "$bridge_port" "$bridge_pid" 60 traci_bridge
  lc_log "$sumo_binary (pid $sumo_pid, TraCI port $sumo_port) + traci_bridge (pid $bridge_pid, port $bridge_port); logs in $logs"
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
