"""Time limits for ``dermis view``'s connections, so slow or stalled clients cannot hold it.

Uvicorn closes a kept-alive connection that goes quiet after a response, but not one that never
finishes its first request's headers (a fresh connection has no timer), and the application reads
bodies with no limit; a few such clients held every upload slot for ever. Here:

- :data:`HEADER_SECONDS`: a connection must deliver a request's complete headers within this time
  of opening (or of its previous response), else it is closed;
- :data:`BODY_SECONDS`: an upload's body must arrive within this time (the routes answer 408);
- :data:`CONNECTIONS_MAX`: connections and requests served at once; beyond, Uvicorn answers 503.
"""

from __future__ import annotations

import asyncio

#: Seconds a connection has to send a request's complete headers.
HEADER_SECONDS = 10.0
#: Seconds an upload has to send its whole body (32 MiB at 4 MB/s; loopback is far faster).
BODY_SECONDS = 8.0
#: Connections and requests answered at once: the page needs a handful, a script many; each idle
#: one is closed after HEADER_SECONDS, so this bounds what stalled clients can hold.
CONNECTIONS_MAX = 256


def header_deadline_protocol():
    """Uvicorn's h11 protocol class with :data:`HEADER_SECONDS` enforced (for ``Config(http=...)``)."""
    from uvicorn.protocols.http.h11_impl import H11Protocol

    class HeaderDeadlineProtocol(H11Protocol):
        """Closes the connection when no new request's headers arrive in time."""

        def connection_made(self, transport) -> None:
            super().connection_made(transport)
            self._arm_header_deadline()

        def on_response_complete(self) -> None:
            super().on_response_complete()
            self._arm_header_deadline()

        def _arm_header_deadline(self) -> None:
            # Uvicorn makes a new cycle object when a request's headers are complete.
            waiting_after = self.cycle
            loop = asyncio.get_running_loop()
            loop.call_later(HEADER_SECONDS, self._close_if_still_waiting, waiting_after)

        def _close_if_still_waiting(self, waiting_after) -> None:
            if self.cycle is waiting_after and not self.transport.is_closing():
                if waiting_after is None or waiting_after.response_complete:
                    self.transport.close()

    return HeaderDeadlineProtocol


async def read_body(request) -> bytes | None:
    """The request's whole body, or None if it did not arrive within :data:`BODY_SECONDS`.

    Raises
    ------
    starlette.requests.ClientDisconnect
        When the client went away before sending it all.
    """
    try:
        return await asyncio.wait_for(request.body(), BODY_SECONDS)
    except TimeoutError:
        return None
