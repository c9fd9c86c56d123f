"""Cross-origin refusal for the ``dermis view`` API: a page the user visits must not drive it.

A browser lets any page send a request to ``http://127.0.0.1:<port>`` (an ``<img>`` for a GET, an
HTML form or ``fetch(..., {mode: "no-cors"})`` for a POST); it only hides the answer from the page.
Those requests still bake (CPU) and replace the server's uploaded profiles and scenes, so every
``/api/`` request that a browser marks as coming from another origin is refused with 403 before it
reaches a route (the OWASP cross-site request forgery rules: check the source origin through the
standard headers, and a custom request header):

- ``Sec-Fetch-Site`` (Fetch Metadata, sent by every current browser) must be ``same-origin`` or
  ``none`` (the user typed or bookmarked the URL). ``same-site`` is refused: pages on
  ``localhost:A`` and ``localhost:B`` are the same *site*, not the same origin.
- ``Origin``, when sent, must be this server's own ``http://<Host>``; ``Referer``, when sent (older
  browsers), must start with it.
- A POST must carry :data:`REQUEST_HEADER`. A cross-origin page can set it only after a CORS
  pre-flight, which this server never grants (it answers no ``OPTIONS``), so a form or a
  ``no-cors`` fetch cannot carry it. The page's uploads send it.

Clients that are not browsers (curl, scripts) send none of the first three headers and pass.
"""

from __future__ import annotations

#: Header every POST must carry (any value): a simple cross-origin request cannot set it.
REQUEST_HEADER = "x-dermis-request"

#: ``Sec-Fetch-Site`` values answered: the page itself, or a URL the user opened directly.
ALLOWED_FETCH_SITES = (b"same-origin", b"none")


def refusal_reason(method: str, headers: dict) -> str | None:
    """Why a request to the API must be refused, or None when it may go on.

    Parameters
    ----------
    method : str
        The HTTP method, upper case.
    headers : dict
        Lower-case header names to values, bytes -> bytes (an ASGI scope's headers).
    """
    own = b"http://" + headers.get(b"host", b"")
    site = headers.get(b"sec-fetch-site")
    if site is not None and site.lower() not in ALLOWED_FETCH_SITES:
        return f"requests from other web pages are refused (Sec-Fetch-Site: {site.decode('latin-1')[:20]})"
    origin = headers.get(b"origin")
    if origin is not None and origin.lower() != own.lower():
        return f"requests from other web origins are refused (Origin: {origin.decode('latin-1')[:80]})"
    referer = headers.get(b"referer")
    if referer is not None and not _same_origin_url(referer, own):
        return "requests from other web pages are refused (their Referer is another origin)"
    if method == "POST" and REQUEST_HEADER.encode() not in headers:
        return f"a POST must carry the header {REQUEST_HEADER} (the page sends it; other web pages cannot)"
    return None


def _same_origin_url(url: bytes, own: bytes) -> bool:
    """Whether ``url`` is ``own`` itself or a path under it (``http://host:port`` then ``/``, ``?``, ``#``)."""
    url, own = url.lower(), own.lower()
    return url == own or (url.startswith(own) and url[len(own) : len(own) + 1] in (b"/", b"?", b"#"))


class SameOrigin:
    """ASGI middleware: refuses (403, JSON) an ``/api/`` request from another web origin.

    See the module docstring for the rules. The page's own files (``/``, ``/assets/``, ``/lib/``)
    are answered to anyone: they are public and cost nothing.

    Parameters
    ----------
    app
        The ASGI application.
    """

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or not scope.get("path", "").startswith("/api/"):
            return await self.app(scope, receive, send)
        reason = refusal_reason(scope.get("method", "GET"), dict(scope.get("headers") or []))
        if reason is None:
            return await self.app(scope, receive, send)
        from starlette.responses import JSONResponse

        return await JSONResponse({"error": reason}, status_code=403)(scope, receive, send)


#: The headers the page adds to its POSTs (for other clients of the API: scripts, tests).
PAGE_HEADERS = {REQUEST_HEADER: "1"}
