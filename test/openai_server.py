"""A real OpenAI-compatible HTTP server on 127.0.0.1 with scripted replies, for the MLLM tests."""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


@dataclass
class Scripted:
    """One answer: HTTP status, the assistant's text (or a raw body), an optional delay."""

    content: str | None = None
    status: int = 200
    delay_s: float = 0.0
    raw_body: str | None = None


@dataclass
class ChatServer:
    replies: list[Scripted] = field(default_factory=list)
    requests: list[dict] = field(default_factory=list)  # {"path", "headers", "body"}

    def __post_init__(self) -> None:
        server = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self) -> None:  # noqa: N802 - http.server's name
                length = int(self.headers.get("Content-Length", 0))
                body = json.loads(self.rfile.read(length) or b"{}")
                server.requests.append({"path": self.path, "headers": dict(self.headers), "body": body})
                reply = server.replies.pop(0) if server.replies else Scripted(status=503, raw_body='{"error": "no reply"}')
                time.sleep(reply.delay_s)
                payload = reply.raw_body if reply.raw_body is not None else json.dumps(_completion(reply.content))
                if reply.status != 200 and reply.raw_body is None:
                    payload = json.dumps({"error": {"message": f"scripted {reply.status}", "type": "server_error"}})
                data = payload.encode()
                try:
                    self.send_response(reply.status)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up (timeout tests)

            def log_message(self, *args) -> None:
                pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


def _completion(content: str | None) -> dict:
    return {
        "id": "chatcmpl-test", "object": "chat.completion", "created": int(time.time()), "model": "scripted",
        "choices": [{"index": 0, "finish_reason": "stop", "message": {"role": "assistant", "content": content}}],
        "usage": {"prompt_tokens": 1, "completion_tokens": 1, "total_tokens": 2},
    }
