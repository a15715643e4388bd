"""A read-only viewer of `hilt serve`'s WebSocket for the bench scripts (serve_soak.py,
panel_bench.py): a raw-socket client, as the page is, that counts every pushed state and answers
the server's pings as a browser does."""
import base64
import os
import socket
import threading


class Viewer(threading.Thread):
    """A read-only viewer: a raw-socket WebSocket client that reads every pushed state and answers
    the server's pings (a browser does; the page itself sends nothing)."""

    def __init__(self, port, cookie):
        super().__init__(daemon=True)
        self.messages, self.pings, self.closed, self.stop = 0, 0, False, False
        self.sock = socket.create_connection(("127.0.0.1", port))
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET /ws HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                           f"Sec-WebSocket-Version: 13\r\nOrigin: http://127.0.0.1:{port}\r\n"
                           f"Cookie: {cookie}\r\n\r\n").encode())
        head = b""
        while b"\r\n\r\n" not in head:
            head += self.sock.recv(4096)
        if b" 101 " not in head.split(b"\r\n")[0]:
            raise RuntimeError(f"WebSocket refused: {head[:200]!r}")
        self.buffer = head.split(b"\r\n\r\n", 1)[1]

    def read(self, n):
        while len(self.buffer) < n:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise EOFError
            self.buffer += chunk
        out, self.buffer = self.buffer[:n], self.buffer[n:]
        return out

    def run(self):
        try:
            while not self.stop:
                b0, b1 = self.read(2)
                n = b1 & 127
                if n == 126:
                    n = int.from_bytes(self.read(2), "big")
                elif n == 127:
                    n = int.from_bytes(self.read(8), "big")
                payload = self.read(n)
                if b0 & 15 == 1:
                    self.messages += 1
                elif b0 & 15 == 9:  # a ping: pong as a browser does (masked, as from a client)
                    self.pings += 1
                    mask = os.urandom(4)
                    self.sock.sendall(bytes([0x8A, 0x80 | n]) + mask +
                                      bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))
                elif b0 & 15 == 8:
                    break
        except (EOFError, OSError):
            pass
        self.closed = True
