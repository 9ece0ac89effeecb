"""Test support: a real SUMO and a real traci_bridge on free ports, started and stopped by the test.

Ports are checked with `ss -ltn`, never by connecting: SUMO takes any connection as its TraCI client.
"""
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

REPO_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # repository root
PACKAGE_DIR = os.path.join(REPO_DIR, "python")  # where lane_change_gym lives
SUMOCFG = os.path.join(REPO_DIR, "sumo_net", "lane_change.sumocfg")  # the scenario


def build_dir_from_argv():
    """Takes '--build-dir DIR' out of sys.argv (default: $LC_BUILD_DIR or build/) and returns DIR."""
    build_dir = os.environ.get("LC_BUILD_DIR", os.path.join(REPO_DIR, "build"))
    if "--build-dir" in sys.argv:
        i = sys.argv.index("--build-dir")
        if i + 1 >= len(sys.argv):
            raise SystemExit("--build-dir needs a directory")
        build_dir = sys.argv[i + 1]
        del sys.argv[i:i + 2]
    return os.path.abspath(build_dir)


def port_listening(port):
    """True when something listens on TCP port (from `ss -ltnH`)."""
    out = subprocess.run(["ss", "-ltnH", f"sport = :{port}"], capture_output=True, text=True, check=True).stdout
    return bool(out.strip())


def free_port():
    """A TCP port nothing listens on now (the kernel's pick for a bound, unconnected socket)."""
    while True:
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        if not port_listening(port):
            return port


def _wait_listening(proc, port, timeout_s, what, log_path):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"{what} exited with status {proc.returncode} before listening on port {port}; "
                               f"log {log_path}:\n{_tail(log_path)}")
        if port_listening(port):
            return
        time.sleep(0.02)
    raise RuntimeError(f"{what} did not listen on port {port} within {timeout_s} s; log {log_path}")


def _tail(path, lines=8):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])
    except OSError:
        return "(no log)"


def _stop(proc, grace_s=5.0):
    if proc is None or proc.poll() is not None:
        return
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


class BridgeStack:
    """One SUMO (`sumo -c sumo_net/lane_change.sumocfg --remote-port P`) and one traci_bridge on it."""

    def __init__(self, build_dir, bridge_args=()):
        self.dir = tempfile.mkdtemp(prefix="lc_python_test_")  # logs and the bridge's work dir
        self.sumo = self.bridge = None  # the child processes (subprocess.Popen)
        bridge_bin = os.path.join(build_dir, "bin", "traci_bridge")
        if not os.access(bridge_bin, os.X_OK):
            raise RuntimeError(f"{bridge_bin} is not built (cmake --build {build_dir} --target traci_bridge)")
        env = dict(os.environ, SUMO_HOME=os.environ.get("SUMO_HOME", "/usr/share/sumo"))
        try:
            self.sumo_port = free_port()  # SUMO's TraCI port
            sumo_log = os.path.join(self.dir, "sumo.log")
            with open(sumo_log, "w") as log:
                self.sumo = subprocess.Popen(["sumo", "-c", SUMOCFG, "--remote-port", str(self.sumo_port),
                                              "--no-step-log", "true"], stdout=log, stderr=subprocess.STDOUT,
                                             env=env)
            _wait_listening(self.sumo, self.sumo_port, 30, "sumo", sumo_log)
            self.port = free_port()  # the bridge's client port
            while self.port == self.sumo_port:
                self.port = free_port()
            bridge_log = os.path.join(self.dir, "bridge.log")
            with open(bridge_log, "w") as log:
                self.bridge = subprocess.Popen([bridge_bin, "--sumo-port", str(self.sumo_port), "--port",
                                                str(self.port), "--work-dir", os.path.join(self.dir, "work"),
                                                *bridge_args], stdout=log, stderr=subprocess.STDOUT, env=env)
            _wait_listening(self.bridge, self.port, 60, "traci_bridge", bridge_log)
        except BaseException:
            self.stop(keep_logs=True)
            raise

    @property
    def address(self):
        """The bridge's address, "127.0.0.1:PORT"."""
        return f"127.0.0.1:{self.port}"

    def stop(self, keep_logs=False):
        """Stops the bridge (which makes SUMO end), then SUMO; removes the logs unless keep_logs."""
        _stop(self.bridge)
        _stop(self.sumo)
        if not keep_logs:
            shutil.rmtree(self.dir, ignore_errors=True)
