"""``dermis view``: the skin pipeline live in a WebGL 2 page, with live re-bakes.

:mod:`dermis.view.plan` records the headless renderer's passes as commands the page replays
(the same GLSL files, assembled for GLSL ES 3.00); :mod:`dermis.view.server` serves the page, the
scene's meshes and the baked bundles (Starlette on Uvicorn). The page's files are in ``assets/``;
lil-gui, its one library, is installed into ``js/node_modules`` by ``scripts/setup.sh`` from the
pinned ``js/package-lock.json``.
"""
