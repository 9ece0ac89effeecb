"""The bridge's wire protocol (PROTOCOL.md, version 1): frames, requests, replies and BridgeError."""
import json
import socket
import struct
import weakref

PROTOCOL_VERSION = 1  # the protocol version this package speaks
MAX_FRAME_BYTES = 1 << 20  # largest payload either side may send, bytes (1 MiB)
_OPEN = weakref.WeakSet()  # this process's connections that completed the handshake and are still open


class BridgeError(RuntimeError):
    """An error reply of the bridge, or a client-side failure, with the protocol's error code in .code.

    Codes sent by the bridge: bad_json, bad_request, unknown_type, handshake_required, version_mismatch,
    not_reset, non_finite_action, busy, frame_too_large, empty_frame, sumo_error. Raised by this client:
    connection (the bridge cannot be reached, closed the connection or did not answer in time) and
    bad_reply (a reply that does not follow PROTOCOL.md).
    """

    def __init__(self, code, message):
        super().__init__(f"{code}: {message}")
        self.code = code  # the protocol's error code (str)
        self.message = message  # what went wrong, as the bridge or the client said it (str)


def parse_address(bridge):
    """Splits "host:port" (or a (host, port) pair) into (host, port) with a clear error when malformed."""
    if isinstance(bridge, (tuple, list)) and len(bridge) == 2:
        host, port = bridge
    elif isinstance(bridge, str) and ":" in bridge:
        host, _, port = bridge.rpartition(":")
    else:
        raise ValueError(f"bridge address must be 'host:port' or (host, port), got {bridge!r}")
    try:
        port = int(port)
    except (TypeError, ValueError):
        raise ValueError(f"bridge port must be an integer, got {port!r} in {bridge!r}") from None
    if not 1 <= port <= 65535:
        raise ValueError(f"bridge port must be in 1..65535, got {port} in {bridge!r}")
    return str(host), port


class BridgeConnection:
    """One TCP connection to a traci_bridge; the hello handshake runs on construction.

    Requests can be split into send() and receive() so that several connections work at once.
    open_to(address) finds one of this process's open connections to a bridge.
    """

    def __init__(self, host="127.0.0.1", port=9100, timeout_s=120.0, client="lane_change_gym"):
        self.address = f"{host}:{port}"  # where the bridge listens, "host:port"
        self.timeout_s = float(timeout_s)  # longest wait for a connection or a reply, s
        try:
            self._sock = socket.create_connection((host, port), timeout=self.timeout_s)
        except OSError as e:
            raise BridgeError("connection", f"cannot connect to the bridge at {self.address}: {e}") from e
        self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._pending = False  # a request was sent and its reply not yet read
        reply = self.request({"type": "hello", "protocol": PROTOCOL_VERSION, "client": client})
        if not isinstance(reply.get("spec"), dict):
            self._drop()
            raise BridgeError("bad_reply", f"the hello reply of {self.address} has no spec object")
        self.spec = reply["spec"]  # the environment spec sent in the hello reply (dict)
        _OPEN.add(self)

    @staticmethod
    def open_to(address):
        """An open connection of this process to the bridge at address ("host:port" as given), or None."""
        for connection in list(_OPEN):
            if connection.address == address and connection.connected:
                return connection
        return None

    @property
    def connected(self):
        """True while the socket is open."""
        return self._sock is not None

    def request(self, message):
        """Sends one request and returns its 'ok' reply; an error reply raises BridgeError with its code."""
        self.send(message)
        return self.receive()

    def send(self, message):
        """Sends one request frame (its reply must then be read with receive())."""
        if self._sock is None:
            raise BridgeError("connection", f"the connection to the bridge at {self.address} is closed")
        if self._pending:
            raise BridgeError("bad_request", "a reply is still outstanding: call receive() first")
        # json.dumps writes non-finite floats as NaN/Infinity, which the bridge reports as non-finite values.
        payload = json.dumps(message).encode("utf-8")
        if len(payload) > MAX_FRAME_BYTES:
            raise BridgeError("frame_too_large", f"request of {len(payload)} bytes exceeds {MAX_FRAME_BYTES}")
        try:
            self._sock.sendall(struct.pack(">I", len(payload)) + payload)
        except OSError as e:
            self._drop()
            raise BridgeError("connection", f"sending to the bridge at {self.address} failed: {e}") from e
        self._pending = True

    def receive(self):
        """Reads the reply to the request sent last; returns it when 'ok', raises BridgeError otherwise."""
        if self._sock is None:
            raise BridgeError("connection", f"the connection to the bridge at {self.address} is closed")
        self._pending = False
        try:
            (length,) = struct.unpack(">I", self._read_exact(4))
            if length == 0 or length > MAX_FRAME_BYTES:
                self._drop()
                raise BridgeError("bad_reply", f"reply frame length {length} from {self.address} "
                                               f"is outside 1..{MAX_FRAME_BYTES}")
            payload = self._read_exact(length)
        except socket.timeout as e:
            self._drop()
            raise BridgeError("connection", f"no reply from the bridge at {self.address} "
                                            f"within {self.timeout_s:g} s") from e
        except OSError as e:
            self._drop()
            raise BridgeError("connection", f"reading from the bridge at {self.address} failed: {e}") from e
        try:
            reply = json.loads(payload.decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as e:
            self._drop()
            raise BridgeError("bad_reply", f"reply from {self.address} is not valid JSON: {e}") from e
        if not isinstance(reply, dict) or reply.get("status") not in ("ok", "error"):
            self._drop()
            raise BridgeError("bad_reply", f"reply from {self.address} has no status 'ok' or 'error'")
        if reply["status"] == "error":
            code = reply.get("code") if isinstance(reply.get("code"), str) else "bad_reply"
            if code in ("busy", "version_mismatch", "frame_too_large", "empty_frame"):
                self._drop()  # the bridge closes the connection after these
            raise BridgeError(code, str(reply.get("message", "")))
        return reply

    def close(self):
        """Sends close (when the connection is still usable) and closes the socket; safe to call twice."""
        if self._sock is None:
            return
        if not self._pending:
            try:
                self.request({"type": "close"})
            except BridgeError:
                pass
        self._drop()

    def _drop(self):
        _OPEN.discard(self)
        if self._sock is not None:
            try:
                self._sock.close()
            finally:
                self._sock = None
        self._pending = False

    def _read_exact(self, n):
        chunks = []
        remaining = n
        while remaining > 0:
            chunk = self._sock.recv(remaining)
            if not chunk:
                raise ConnectionError("the bridge closed the connection")
            chunks.append(chunk)
            remaining -= len(chunk)
        return b"".join(chunks)
