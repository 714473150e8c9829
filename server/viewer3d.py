"""viser inside the server process: one ``ViserServer`` on loopback, one scene per dashboard view.

**One uvicorn worker runs viser.** The ``ViserServer`` (its own thread and event loop, on
127.0.0.1 and a free port) lives in the FastAPI process, and the views' scenes live in its
memory: run the app with a single worker (``uvicorn server.app:app`` without ``--workers``,
or ``--workers 1``). With several workers a scene created by one worker is unknown to the
others and the 3D view would show "this view has expired".

How a view token reaches its scene: the dashboard asks ``POST /api/scenes`` for a token and
loads ``viser/<token>/`` in an iframe. viser's client opens its websocket on its page's own URL
(``window.location`` without the query and the trailing slash), i.e. ``…/viser/<token>``;
the relay route (``server.viewer_routes``) accepts it there and opens
``ws://127.0.0.1:<port>/<token>`` to viser. When viser accepts that connection, the hub reads
the request path of the new connection (at viser's connection level, before any message
flows), remembers ``client_id -> token``, and when viser declares the client connected
(after the client's first camera message) builds that view's scene on that client only.

Camera: a view may ask for an initial camera (``SceneSpec.camera``, default: every board in
view); each new client of the view starts there, and every camera message a client of the view
sends afterwards (orbit, zoom, resize) becomes the view's camera, which the dashboard reads back
(``camera(token)``) to keep in its permalink.

Time: ``set_time(token, t)`` computes every board's attitude once and sends it to each client
of the view as one atomic update (``client.atomic()``), never one message per sample.
"""

from __future__ import annotations

import logging
import secrets
import threading
import time
from collections import OrderedDict
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

import viser
from fastapi import FastAPI
from fastapi.concurrency import run_in_threadpool

from server.scene import CameraPose, ClientScene, SceneSpec, build_client_scene

logger = logging.getLogger(__name__)

LOOPBACK = "127.0.0.1"
MAX_SCENES = 256  # the oldest views without a live client are forgotten beyond this
EXPIRED = "This 3D view has expired: reload the dashboard."


class UnknownSceneError(KeyError):
    """No scene has this token (never created, deleted, or forgotten)."""


class ViewerHub:
    """The process's viser server and the scenes of the dashboard's views.

    Thread-safe: the app calls it from request threads, viser from its own threads.
    """

    def __init__(self, host: str = LOOPBACK, port: int = 0) -> None:
        self._host = host
        self._port = port
        self._server: viser.ViserServer | None = None
        self._lock = threading.RLock()
        self._scenes: OrderedDict[str, SceneSpec] = OrderedDict()
        self._token_of_client: dict[int, str] = {}
        self._views: dict[str, dict[int, ClientScene]] = {}
        self.last_frame_s: float | None = None
        """Wall time of the last ``set_time`` (compute + queue, all clients), s."""

    # --- lifecycle ---------------------------------------------------------------------

    def start(self) -> None:
        """Start viser on loopback (port 0 = a free one); blocks until it listens."""
        if self._server is not None:
            return
        server = viser.ViserServer(host=self._host, port=self._port, verbose=False)
        server.gui.configure_theme(show_logo=False, show_share_button=False)
        # The dashboard embeds the view in a small iframe: viser's control panel starts
        # minimized (a bar the user can open) so it does not cover the boards.
        server.gui.main_panel.minimize()
        # Plain lighting: no HDRI environment, no shadow maps. The boards read as well, and a
        # browser without a GPU (software WebGL) draws a frame several times faster.
        server.scene.configure_environment_map(None)
        server.scene.configure_default_lights(enabled=True, cast_shadow=False)
        infra = server._websock_server  # the connection level: it sees each request's path
        infra.on_client_connect(self._on_connection)
        infra.on_client_disconnect(self._on_connection_closed)
        server.on_client_connect(self._on_client)
        server.on_client_disconnect(self._on_client_gone)
        self._server = server
        logger.info("viser listening on %s:%d", self._host, self.port)

    def stop(self) -> None:
        """Stop viser and forget every scene."""
        server, self._server = self._server, None
        if server is not None:
            server.stop()
        with self._lock:
            self._scenes.clear()
            self._views.clear()
            self._token_of_client.clear()

    @property
    def port(self) -> int:
        """The loopback port viser listens on (the relay's upstream)."""
        if self._server is None:
            raise RuntimeError("the viewer hub is not started")
        return self._server.get_port()

    @property
    def server(self) -> viser.ViserServer:
        if self._server is None:
            raise RuntimeError("the viewer hub is not started")
        return self._server

    def upstream_url(self, token: str) -> str:
        """viser's websocket for ``token``'s view (the path carries the token)."""
        return f"ws://{LOOPBACK}:{self.port}/{token}"

    # --- scenes --------------------------------------------------------------------------

    def create_scene(self, spec: SceneSpec) -> str:
        """Register a view; return its unguessable token."""
        token = secrets.token_urlsafe(16)
        with self._lock:
            self._scenes[token] = spec
            self._views[token] = {}
            self._forget_old()
        return token

    def has_scene(self, token: str) -> bool:
        with self._lock:
            return token in self._scenes

    def scene(self, token: str) -> SceneSpec:
        """The view's spec.

        Raises:
            UnknownSceneError: unknown token.
        """
        with self._lock:
            try:
                return self._scenes[token]
            except KeyError:
                raise UnknownSceneError(token) from None

    def client_scenes(self, token: str) -> list[ClientScene]:
        """The live clients showing ``token``'s view (for tests and the info endpoint)."""
        with self._lock:
            return list(self._views.get(token, {}).values())

    def camera(self, token: str) -> CameraPose | None:
        """The view's camera: the last one a client reported, else the one it was created with.

        Raises:
            UnknownSceneError: unknown token.
        """
        spec = self.scene(token)
        with self._lock:
            return spec.camera

    def set_camera(self, token: str, camera: CameraPose) -> int:
        """Move the camera of every client of the view (and of clients to come).

        Returns:
            How many live clients were moved.

        Raises:
            UnknownSceneError: unknown token.
        """
        spec = self.scene(token)
        with self._lock:
            spec.camera = camera
            views = list(self._views.get(token, {}).values())
        for view in views:
            camera.apply(view.client.camera)
        return len(views)

    def delete_scene(self, token: str) -> bool:
        """Forget a view; its open clients are cleared and told so. False if unknown."""
        with self._lock:
            spec = self._scenes.pop(token, None)
            views = self._views.pop(token, {})
        for view in views.values():
            view.clear("This 3D view was closed.")
        return spec is not None

    def set_time(self, token: str, when: float) -> float:
        """Pose every board of the view at time ``when`` (s), clamped to the runs' span.

        Returns:
            The time actually shown.

        Raises:
            UnknownSceneError: unknown token.
        """
        start = time.perf_counter()
        spec = self.scene(token)
        lo, hi = spec.t_range
        when = min(max(float(when), lo), hi)
        poses = spec.poses_at(when)
        with self._lock:
            spec.time_s = when
            views = list(self._views.get(token, {}).values())
        for view in views:
            view.apply(poses, when)
        self.last_frame_s = time.perf_counter() - start
        return when

    def _forget_old(self) -> None:
        while len(self._scenes) > MAX_SCENES:
            idle = next((t for t in self._scenes if not self._views.get(t)), None)
            if idle is None:
                return
            self._scenes.pop(idle)
            self._views.pop(idle, None)

    # --- viser callbacks -----------------------------------------------------------------

    async def _on_connection(self, conn: Any) -> None:
        """Connection level (before any message): map the client to the token in its path."""
        live = getattr(self.server._websock_server, "_live_connections", {})
        ws = live.get(conn.client_id)
        path = ws.request.path if ws is not None and ws.request is not None else ""
        token = path.partition("?")[0].strip("/").split("/")[0]
        with self._lock:
            self._token_of_client[conn.client_id] = token

    async def _on_connection_closed(self, conn: Any) -> None:
        with self._lock:
            self._token_of_client.pop(conn.client_id, None)

    def _on_client(self, client: viser.ClientHandle) -> None:
        """viser's "connected" (after the first camera message): build the client's scene."""
        with self._lock:
            token = self._token_of_client.get(client.client_id, "")
            spec = self._scenes.get(token)
        if spec is None:
            client.scene.add_label("/expired", EXPIRED, position=(0.0, 0.0, 0.0))
            logger.info("viser client %d: unknown view token", client.client_id)
            return
        if spec.dark:  # this client only: other views keep their own theme
            client.gui.configure_theme(dark_mode=True, show_logo=False, show_share_button=False)
        own_default = CameraPose.of_client(client.camera)  # the client's first message
        view = build_client_scene(client, spec)  # ... which tells it the view's camera
        with self._lock:
            if token in self._views:
                self._views[token][client.client_id] = view

        def camera_moved(camera: viser.CameraHandle) -> None:
            pose = CameraPose.of_client(camera)
            if pose.close_to(own_default):
                return  # a message sent before the client applied the view's camera
            with self._lock:
                if self._scenes.get(token) is spec:
                    spec.camera = pose

        client.camera.on_update(camera_moved)
        if view.shown_s != spec.time_s:  # the dashboard moved time while we built
            view.apply(spec.poses_at(spec.time_s), spec.time_s)

    def _on_client_gone(self, client: viser.ClientHandle) -> None:
        with self._lock:
            for views in self._views.values():
                views.pop(client.client_id, None)


@asynccontextmanager
async def viewer_lifespan(app: FastAPI, *, port: int = 0) -> AsyncIterator[ViewerHub]:
    """Run a ``ViewerHub`` for the app's lifetime, as ``app.state.viewer_hub``.

    Use inside the app's own lifespan: ``async with viewer_lifespan(app): yield``.
    One uvicorn worker runs viser (see the module docstring).
    """
    hub = ViewerHub(port=port)
    await run_in_threadpool(hub.start)
    app.state.viewer_hub = hub
    try:
        yield hub
    finally:
        await run_in_threadpool(hub.stop)
