"""A planner-link client for the tests and docs/LIVE.md (Python standard library only).

PlannerClient speaks ilmr-run's JSON-RPC 2.0, one message per line, over a
Unix or TCP socket; Server starts `ilmr-run --listen` and stops it.
"""
import json
import os
import select
import signal
import socket
import subprocess
import tempfile
import threading
import time


class RpcError(Exception):
    def __init__(self, error):
        super().__init__(f"{error.get('code')}: {error.get('message')}")
        self.code = error.get("code")
        self.message = error.get("message")


class PlannerClient:
    def __init__(self, address, timeout=10.0):
        kind, _, rest = address.partition(":")
        if kind == "unix":
            self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            self.sock.connect(rest)
        else:
            host, _, port = rest.rpartition(":")
            self.sock = socket.create_connection((host, int(port)))
        self.sock.settimeout(timeout)
        self.timeout = timeout
        self.buf = b""
        self.next_id = 1
        self.notifications = []  # (method, params) in arrival order

    def close(self):
        self.sock.close()

    def send_raw(self, data: bytes):
        self.sock.settimeout(self.timeout)  # read_message may have left a short one
        self.sock.sendall(data)

    def read_message(self, timeout=None):
        deadline = time.monotonic() + (timeout or self.timeout)
        while b"\n" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no message from ilmr-run")
            self.sock.settimeout(left)
            chunk = self.sock.recv(1 << 16)
            if not chunk:
                raise ConnectionError("ilmr-run closed the connection")
            self.buf += chunk
        line, _, self.buf = self.buf.partition(b"\n")
        return json.loads(line)

    def reply(self, want_id, timeout=None):
        """The reply with id `want_id` (None: the next reply of any id); notifications are kept."""
        while True:
            msg = self.read_message(timeout)
            if "method" in msg and "id" not in msg:
                self.notifications.append((msg["method"], msg["params"]))
                continue
            if want_id is None or msg.get("id") == want_id:
                return msg

    def call(self, method, **params):
        msg_id = self.next_id
        self.next_id += 1
        self.send_raw((json.dumps({"jsonrpc": "2.0", "id": msg_id, "method": method,
                                   "params": params}) + "\n").encode())
        msg = self.reply(msg_id)
        if "error" in msg:
            raise RpcError(msg["error"])
        return msg["result"]

    def wait_for(self, predicate, timeout=10.0):
        """Reads notifications until predicate(method, params) holds; returns that params."""
        deadline = time.monotonic() + timeout
        for method, params in self.notifications:
            if predicate(method, params):
                return params
        while time.monotonic() < deadline:
            try:
                msg = self.read_message(deadline - time.monotonic())
            except TimeoutError:
                break
            if "method" in msg and "id" not in msg:
                self.notifications.append((msg["method"], msg["params"]))
                if predicate(msg["method"], msg["params"]):
                    return msg["params"]
        raise TimeoutError("the awaited notification did not come")

    def events(self):
        return [p for m, p in self.notifications if m == "event"]


class Server:
    """`ilmr-run --listen ADDRESS` in a temporary folder; a context manager."""

    def __init__(self, *extra, tcp=False):
        self.dir = tempfile.TemporaryDirectory(prefix="ilmr-live-")
        binary = os.environ.get("ILMR_RUN", "ilmr-run")
        if tcp:
            self.token_file = os.path.join(self.dir.name, "token")
            listen = "tcp:127.0.0.1:0"
            extra = ("--token-file", self.token_file) + extra
        else:
            self.token_file = None
            listen = "unix:" + os.path.join(self.dir.name, "ilmr.sock")
        self.proc = subprocess.Popen([binary, "--listen", listen, *extra], stdin=subprocess.DEVNULL,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.address = None
        deadline = time.monotonic() + 20
        err = b""
        while self.address is None and time.monotonic() < deadline:
            ready, _, _ = select.select([self.proc.stderr], [], [], 0.5)
            if ready:
                line = self.proc.stderr.readline()
                if not line:
                    break
                err += line
                text = line.decode()
                if "listening on unix:" in text:
                    self.address = "unix:" + text.split("listening on unix:")[1].split()[0]
                elif "listening on tcp:" in text:
                    self.address = "tcp:" + text.split("listening on tcp:")[1].split(";")[0]
        if self.address is None:
            self.proc.kill()
            raise RuntimeError("ilmr-run --listen did not start: " + err.decode())
        # Keep reading its stderr so the server never blocks on a full pipe.
        self.stderr = [err.decode()]
        threading.Thread(target=lambda: self.stderr.extend(
            l.decode() for l in self.proc.stderr), daemon=True).start()

    def token(self):
        with open(self.token_file) as f:
            return f.read().strip()

    def client(self, auth=True):
        c = PlannerClient(self.address)
        if self.token_file and auth:
            c.call("auth", token=self.token())
        return c

    def stop(self, timeout=20):
        """SIGTERM: a controlled stop, then exit. Returns (exit status, stdout)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            out, _ = self.proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out, _ = self.proc.communicate()
        return self.proc.returncode, out.decode()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        self.dir.cleanup()
