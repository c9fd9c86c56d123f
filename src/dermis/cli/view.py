"""``dermis view``: the skin pipeline live in the browser (a local Starlette + Uvicorn server).

Thin: the server and the page are :mod:`dermis.view`.
"""

from __future__ import annotations

from pathlib import Path

import click

from dermis.errors import DermisError

#: Hosts that only this machine can reach.
_LOOPBACK = ("127.0.0.1", "localhost", "::1")


@click.command("view")
@click.argument("scene", default="head")
@click.option(
    "--port", type=click.IntRange(0, 65535), default=8765, show_default=True, help="TCP port (0: any free one)."
)
@click.option(
    "--host",
    default="127.0.0.1",
    show_default=True,
    help="Address to listen on; anything but loopback makes the viewer reachable from other machines.",
)
@click.option("--no-browser", is_flag=True, help="Only print the URL; do not open a browser.")
@click.option(
    "--export",
    "export",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Write a static copy of the viewer to this folder (every registered profile pre-baked, re-bake "
    "disabled) instead of serving.",
)
@click.option(
    "--force",
    is_flag=True,
    help="With --export: replace an earlier export in DIR (a folder with other files is never replaced).",
)
def command(scene: str, port: int, host: str, no_browser: bool, export: Path | None, force: bool) -> None:
    """Serve SCENE (built-in name, .toml scene or .gltf/.glb/.obj mesh) to a WebGL 2 page.

    The page runs the renderer's own shaders and re-bakes the textures when a profile control
    changes. Ctrl-C stops the server. With --export DIR, write the page, the scene and every
    registered profile's textures to DIR for any static file host instead.
    """
    if export is not None:
        from dermis.cli.progress import job_progress
        from dermis.view.export import export_site

        with job_progress(f"exporting the viewer of {scene}", long=True) as update:
            export_site(scene, export, force=force, progress=update)
        click.echo(f"dermis view: wrote a static copy of {scene} to {export} (serve the folder; re-bake is disabled)")
        return
    if force:
        raise DermisError("--force applies to --export only")
    if not host.strip():
        # The socket layer reads an empty host as every interface, with no name for the URL.
        raise DermisError("--host is empty; give an address (127.0.0.1, or 0.0.0.0 for every interface)")
    from dermis.view.server import LOOPBACK_HOST_NAMES, create_app, listen, serve

    # On loopback only loopback names are answered (DNS rebinding); on a network address any name is.
    allowed_hosts = LOOPBACK_HOST_NAMES if host in _LOOPBACK else None
    app = create_app(scene, allowed_hosts)  # a bad scene fails here, before anything listens
    try:
        listener = listen(host, port)
    except OSError as error:
        raise DermisError(
            f"cannot listen on {host}:{port}: {error.strerror or error}; choose another --port or --host"
        ) from None
    except (UnicodeError, ValueError) as error:
        raise DermisError(f"--host {host!r} is not an address: {error}") from None
    bound_port = listener.getsockname()[1]
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{bound_port}/"
    if host not in _LOOPBACK:
        click.echo(
            f"dermis view: listening on {host}, reachable from other machines on that network (--host)", err=True
        )
    click.echo(f"dermis view: {url} (Ctrl-C stops)")
    if not no_browser:
        import webbrowser

        try:
            webbrowser.open(url)
        except webbrowser.Error:
            click.echo("dermis view: no browser found; open the URL above", err=True)
    serve(app, listener)
