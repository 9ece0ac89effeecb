# Shared functions of the launch scripts (source it; needs bash). Ports are checked with `ss -ltn`,
# never by connecting: SUMO takes any connection to its TraCI port as its client.

lc_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
lc_started_pids=()   # processes this script started, stopped on exit (last started first)

# lc_log MESSAGE...: prints a message prefixed with the script's name.
lc_log() { echo "[$(basename "$0")] $*" >&2; }

# lc_die MESSAGE...: prints the message and exits 1 (the exit trap stops what was started).
lc_die() { lc_log "error: $*"; exit 1; }

# lc_port_in_use PORT: true when something listens on TCP PORT.
lc_port_in_use() {
  [ -n "$(ss -ltnH "sport = :$1" 2>/dev/null)" ]
}

# lc_port_served PORT: true when something listens on TCP PORT or holds a connection accepted on it (SUMO
# stops listening once its TraCI client is connected).
lc_port_served() {
  lc_port_in_use "$1" || [ -n "$(ss -tnH state established "sport = :$1" 2>/dev/null)" ]
}

# lc_valid_port VALUE: true when VALUE is a TCP port number 1..65535.
lc_valid_port() {
  [[ "$1" =~ ^[0-9]{1,5}$ ]] && [ "$((10#$1))" -ge 1 ] && [ "$((10#$1))" -le 65535 ]
}

# lc_port_user PORT: prints who listens on PORT ("\"name\",pid=N,fd=M"), or "another process".
lc_port_user() {
  local who
  who="$(ss -ltnpH "sport = :$1" 2>/dev/null | grep -o 'users:(([^)]*' | head -1 | sed 's/users:((//')"
  echo "${who:-another process}"
}

# lc_require_free_port PORT WHAT: exits with a clear message when PORT is already in use.
lc_require_free_port() {
  if lc_port_in_use "$1"; then
    lc_die "port $1 (for $2) is already in use by $(lc_port_user "$1"); choose another one (see --help) or stop that process"
  fi
}

# lc_require_value OPTION ARGS...: exits with a clear message when OPTION has no value after it.
lc_require_value() {
  [ $# -ge 2 ] && [ -n "$2" ] || lc_die "$1 needs a value (see --help)"
}

# lc_require_sumo BINARY: exits with a clear message when sumo / sumo-gui is not installed.
lc_require_sumo() {
  command -v "$1" >/dev/null || lc_die "$1 not found: install SUMO with launch_scripts/install_deps.sh (Debian package sumo)"
}

# lc_require_file FILE WHAT: exits with a clear message when FILE does not exist.
lc_require_file() {
  [ -f "$1" ] || lc_die "$2 $1 not found: give an existing file (see --help)"
}

# lc_wait_listening PORT PID TIMEOUT_S WHAT [LOG]: waits until PORT listens; exits (showing the end of LOG)
# if PID dies or time runs out.
lc_wait_listening() {
  local port="$1" pid="$2" timeout="$3" what="$4" log="${5:-}" waited=0
  while ! lc_port_in_use "$port"; do
    if ! kill -0 "$pid" 2>/dev/null; then
      [ -n "$log" ] && [ -f "$log" ] && { lc_log "last lines of $log:"; tail -n 5 "$log" >&2; }
      lc_die "$what (pid $pid) exited before listening on port $port"
    fi
    sleep 0.05
    waited=$((waited + 1))
    [ "$waited" -le $((timeout * 20)) ] || lc_die "$what (pid $pid) did not listen on port $port within ${timeout}s"
  done
}

# lc_stop_pid PID [GRACE_S]: SIGTERM, up to GRACE_S (default 3) s grace, then SIGKILL.
lc_stop_pid() {
  local pid="$1" grace="${2:-3}" i
  kill -0 "$pid" 2>/dev/null || { wait "$pid" 2>/dev/null || true; return 0; }
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < grace * 10; i++)); do
    kill -0 "$pid" 2>/dev/null || { wait "$pid" 2>/dev/null || true; return 0; }
    sleep 0.1
  done
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
}

# lc_cleanup: stops every started process (installed as the exit trap): SIGTERM to all, last started
# first, so that supervisors stop together instead of restarting what another one stopped; then waits
# for each (5 s grace, enough for a supervisor to stop its own child) and kills what is left.
lc_cleanup() {
  local i
  for ((i = ${#lc_started_pids[@]} - 1; i >= 0; i--)); do
    kill -TERM "${lc_started_pids[$i]}" 2>/dev/null || true
  done
  for ((i = ${#lc_started_pids[@]} - 1; i >= 0; i--)); do
    lc_stop_pid "${lc_started_pids[$i]}" 5
  done
  lc_started_pids=()
}
trap lc_cleanup EXIT
trap 'lc_log "interrupted"; exit 130' INT
trap 'lc_log "terminated"; exit 143' TERM

# lc_start LOGFILE CMD...: starts CMD in the background (output to LOGFILE, "" keeps it on the terminal),
# records it for cleanup; sets lc_last_pid.
lc_start() {
  local log="$1"
  shift
  if [ -n "$log" ]; then
    mkdir -p "$(dirname "$log")"
    "$@" >"$log" 2>&1 &
  else
    "$@" &
  fi
  lc_last_pid=$!
  lc_started_pids+=("$lc_last_pid")
}

# lc_require_display: exits with a clear message when there is no X display for sumo-gui.
lc_require_display() {
  [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ] || lc_die "--gui needs a display for sumo-gui (DISPLAY is not set)"
}

# lc_build_dir: the build directory (LC_BUILD_DIR or build/).
lc_build_dir() { echo "${LC_BUILD_DIR:-$lc_root/build}"; }

# lc_ensure_built: builds the programs (not the tests) when agent, traci_bridge or rollout is missing.
lc_ensure_built() {
  local bin
  bin="$(lc_build_dir)/bin"
  if [ ! -x "$bin/agent" ] || [ ! -x "$bin/traci_bridge" ] || [ ! -x "$bin/rollout" ]; then
    lc_log "building the programs (agent, traci_bridge or rollout missing in $bin)"
    "$lc_root/launch_scripts/build.sh" --programs >&2
  fi
}

# lc_free_port: prints a TCP port nobody listens on (checked with ss; random start in 20000-29999).
lc_free_port() {
  local port=$((20000 + RANDOM % 10000))
  while lc_port_in_use "$port"; do port=$((port + 1)); done
  echo "$port"
}
