"""A service call that sends an unanswered request again.

Fast DDS drops the reply to a request sent before the server has matched this client's reply reader (a fresh
client, a server that just appeared); a request that is safe to repeat is therefore sent again."""

from __future__ import annotations

import threading
from typing import Any


def call_with_resend(client: Any, request: Any, timeout: float, attempts: int = 1) -> Any | None:
    """The reply, or None when none came within `timeout` over `attempts` sends. The client's node must be spun
    by another thread."""
    for _ in range(attempts):
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _, answered=done: answered.set())
        if done.wait(timeout / attempts):
            return future.result()
        client.remove_pending_request(future)
    return None
