/**
 * The 3D view: viser's page (served by the Dizzy server at `viser/<token>/`) in an iframe,
 * one scene per set of boards. The scene is created for the comparison's current runs
 * (colours and labels as in the plots) and recreated, the old one deleted, when that set
 * changes. Time follows the dashboard's cursor through `PUT /api/scenes/{token}/time`,
 * coalesced by `latestSender` (one request in flight, one per frame at most, latest wins).
 * The camera lives in viser; this view reads it back (while the pointer is over the iframe,
 * when it leaves, and on demand) so permalinks can keep it.
 *
 * A browser that renders WebGL in software (no GPU: SwiftShader, llvmpipe; headless chromium)
 * spends most of a core drawing viser's canvas, which slows the whole dashboard: there the
 * view waits for a click ("Show the 3D view"), remembered in localStorage.
 */
import { ApiError, type Api } from "../api/client";
import type { Camera, SceneInfo } from "../api/types";
import { latestSender, type LatestSender, type LatestStats } from "../state/latest";
import type { CameraState } from "../state/permalink";
import { h } from "./dom";

export interface Viewer3dBody {
  runId: string;
  label: string;
  color: string;
}

export interface Viewer3dContext {
  api: Api;
  /** The view's camera (null: the viewer's default framing) for a new scene. */
  camera: () => CameraState | null;
  /** The user moved the camera (read back from the server). */
  onCamera: (camera: CameraState) => void;
}

export interface Viewer3dInfo {
  token: string | null;
  url: string | null;
  /** Scenes created by this view so far. */
  scenes: number;
  bodies: string[];
  /** The last time asked for, and the last time the server confirmed, s. */
  wantedT: number | null;
  shownT: number | null;
  /** Server time to pose the boards, last PUT, ms. */
  frameMs: number | null;
  time: LatestStats;
  message: string | null;
  /** False while a software-WebGL browser waits for the user's click. */
  armed: boolean;
}

export interface Viewer3dHandle {
  readonly el: HTMLElement;
  /** Show these runs of a log (recreates the scene only when the set changes). */
  setBodies(logId: string, bodies: Viewer3dBody[], t: number | null): void;
  setTime(t: number): void;
  /** Load viser's page from now on (the comparison calls it once its plots are drawn, so the
   *  iframe's page and WebGL start-up do not compete with the first paint). */
  start(): void;
  /** Read the camera back from the server; reports it through `onCamera` when it moved. */
  syncCamera(): Promise<void>;
  info(): Viewer3dInfo;
  destroy(): void;
}

const CAMERA_POLL_MS = 1000;
const SOFTWARE_OK_KEY = "dizzy.3d.software-ok";

/** What kind of WebGL this browser has ("none", "software" or "gpu"), probed once. */
let glKind: "none" | "software" | "gpu" | null = null;
export function webglKind(): "none" | "software" | "gpu" {
  if (glKind) return glKind;
  try {
    const gl = document.createElement("canvas").getContext("webgl");
    if (!gl) return (glKind = "none");
    const ext = gl.getExtension("WEBGL_debug_renderer_info");
    const renderer = String(ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER));
    gl.getExtension("WEBGL_lose_context")?.loseContext();
    glKind = isSoftwareRenderer(renderer) ? "software" : "gpu";
  } catch {
    glKind = "none";
  }
  return glKind;
}

/** The dashboard's theme (the toggle, else the system's); the page is rebuilt when it flips. */
function darkTheme(): boolean {
  const set = document.documentElement.dataset.theme;
  return set ? set === "dark" : window.matchMedia?.("(prefers-color-scheme: dark)").matches ?? false;
}

export function isSoftwareRenderer(renderer: string): boolean {
  return /swiftshader|llvmpipe|softpipe|software|basic render driver/i.test(renderer);
}
const START_FALLBACK_MS = 8000;

export function toCameraState(c: Camera): CameraState {
  return { position: [...c.position], look_at: [...c.look_at], up_direction: c.up_direction ? [...c.up_direction] : [0, 0, 1] };
}

/** Same camera within rounding (the client echoes what it was told in float32). */
export function sameCamera(a: CameraState | null, b: CameraState | null, tol = 1e-3): boolean {
  if (!a || !b) return a === b;
  const close = (x: number[], y: number[]) => x.every((v, i) => Math.abs(v - y[i]) <= tol * Math.max(1, Math.abs(v)));
  return close(a.position, b.position) && close(a.look_at, b.look_at) && close(a.up_direction, b.up_direction);
}

export function createViewer3d(ctx: Viewer3dContext): Viewer3dHandle {
  const { api } = ctx;
  const frame = h("iframe", { class: "viewer3d-frame", testid: "viewer3d-frame", title: "3D view of the boards" });
  const note = h("span", { class: "panel-note", testid: "viewer3d-note" });
  const message = h("p", { class: "panel-absent", testid: "viewer3d-message", hidden: true });
  const el = h("section", { class: "panel viewer3d", testid: "viewer3d" },
    h("header", { class: "panel-head" }, h("h3", {}, "3D view"), note),
    message, frame);
  frame.hidden = true;
  const loadBtn = h("button", { class: "primary", testid: "viewer3d-load", hidden: true, onclick: () => arm(true) }, "Show the 3D view");
  el.insertBefore(loadBtn, frame);

  let scene: SceneInfo | null = null;
  let sig = "";
  let gen = 0;
  let scenes = 0;
  let wantedT: number | null = null;
  let shownT: number | null = null;
  let frameMs: number | null = null;
  let known: CameraState | null = null;
  let msg: string | null = null;
  let poll: number | undefined;
  let disposed = false;
  let started = false;
  let want: { logId: string; bodies: Viewer3dBody[] } | null = null;
  let armed = webglKind() === "gpu" || localStorage.getItem(SOFTWARE_OK_KEY) === "1";

  const sendTime = (t: number) => {
    const s = scene;
    if (!s) return Promise.resolve();
    return api.setSceneTime(s.token, t).then((r) => {
      if (scene === s) { shownT = r.t; frameMs = r.frame_ms; renderNote(); }
    }, (err: unknown) => {
      // The server no longer knows the current scene (it restarted, or forgot an idle view):
      // make a new one for the same runs. (A 404 for a scene being replaced is expected.)
      if (err instanceof ApiError && err.status === 404 && scene === s && want && !disposed) {
        scene = null;
        void create(++gen, want.logId, want.bodies, wantedT);
        return;
      }
      throw err;
    });
  };
  const newSender = () => latestSender(sendTime);
  let sender: LatestSender<number> = newSender();

  const renderNote = () => {
    const names = scene?.bodies.map((b) => b.label).join(", ") ?? "";
    note.textContent = scene ? `${names} · drag to orbit, wheel to zoom${shownT !== null ? ` · t ${shownT.toFixed(2)} s` : ""}` : "";
  };
  const showMessage = (text: string | null) => {
    msg = text;
    message.hidden = text === null;
    message.textContent = text ?? "";
    frame.hidden = text !== null || !scene;
  };

  const drop = (s: SceneInfo | null) => {
    if (s) api.deleteScene(s.token).catch(() => undefined); // gone already is fine
  };

  const syncCamera = async () => {
    const s = scene;
    if (!s) return;
    try {
      const cam = toCameraState(await api.sceneCamera(s.token));
      if (scene !== s || sameCamera(cam, known)) return;
      known = cam;
      ctx.onCamera(cam);
    } catch {
      // no client yet, or the scene expired: nothing to keep
    }
  };

  const create = async (g: number, logId: string, bodies: Viewer3dBody[], t: number | null) => {
    const old = scene;
    if (old) await syncCamera(); // the new scene keeps the camera the user had
    scene = null;
    drop(old);
    if (g !== gen || disposed) return;
    let created: SceneInfo;
    try {
      created = await api.createScene({
        log_id: logId, run_ids: bodies.map((b) => b.runId), labels: bodies.map((b) => b.label),
        colors: bodies.map((b) => b.color), t, camera: ctx.camera(), dark: darkTheme(),
      });
    } catch (err) {
      if (g === gen) showMessage(`The 3D view is not available: ${(err as Error).message}`);
      return;
    }
    if (g !== gen || disposed) { drop(created); return; }
    scene = created;
    scenes++;
    known = created.camera ? toCameraState(created.camera) : null;
    shownT = created.t;
    if (started) frame.src = api.sceneUrl(created);
    else window.setTimeout(() => handle.start(), START_FALLBACK_MS); // plots never drawn (an error)
    showMessage(null);
    renderNote();
    if (wantedT !== null && wantedT !== created.t) sender.push(wantedT);
  };

  /** Software WebGL: nothing is created until the user asks (then remembered). */
  const arm = (byUser: boolean) => {
    if (armed) return;
    armed = true;
    if (byUser) localStorage.setItem(SOFTWARE_OK_KEY, "1");
    loadBtn.hidden = true;
    if (want && want.bodies.length) {
      const g = ++gen;
      void create(g, want.logId, want.bodies, wantedT);
    }
  };
  const showArmPrompt = () => {
    const kind = webglKind();
    showMessage(kind === "none"
      ? "This browser has no WebGL: the 3D view cannot be drawn."
      : "This browser draws WebGL in software (no GPU acceleration), which slows the whole dashboard while the 3D view is open.");
    loadBtn.hidden = kind === "none";
  };

  const stopPoll = () => { window.clearInterval(poll); poll = undefined; };
  frame.addEventListener("mouseenter", () => {
    stopPoll();
    poll = window.setInterval(() => void syncCamera(), CAMERA_POLL_MS);
  });
  frame.addEventListener("mouseleave", () => { stopPoll(); void syncCamera(); });

  const onPageHide = () => {
    // Leaving the page: free the scene (keepalive lets the request outlive the page).
    if (scene) void fetch(api.url(`/api/scenes/${encodeURIComponent(scene.token)}`), { method: "DELETE", keepalive: true }).catch(() => undefined);
  };
  window.addEventListener("pagehide", onPageHide);

  const handle: Viewer3dHandle = {
    el,
    setBodies(logId, bodies, t) {
      const next = JSON.stringify([logId, bodies]);
      if (next === sig) return;
      sig = next;
      const g = ++gen;
      sender.cancel();
      sender = newSender();
      if (t !== null) wantedT = t;
      want = { logId, bodies };
      if (!armed && bodies.length) {
        const old = scene;
        scene = null;
        drop(old);
        showArmPrompt();
        return;
      }
      if (!bodies.length) {
        const old = scene;
        scene = null;
        drop(old);
        renderNote();
        showMessage("The 3D view shows the boards once the variants' runs are ready.");
        return;
      }
      void create(g, logId, bodies, wantedT);
    },
    setTime(t) {
      if (!Number.isFinite(t) || t === wantedT) return; // the hover, then the same cursor committed
      wantedT = t;
      if (scene) sender.push(t);
    },
    start() {
      if (started || disposed) return;
      started = true;
      if (scene) frame.src = api.sceneUrl(scene);
    },
    syncCamera,
    info: () => ({
      token: scene?.token ?? null, url: scene ? api.sceneUrl(scene) : null, scenes,
      bodies: scene?.bodies.map((b) => b.key) ?? [], wantedT, shownT, frameMs,
      time: sender.stats(), message: msg, armed,
    }),
    destroy() {
      disposed = true;
      gen++;
      stopPoll();
      sender.cancel();
      window.removeEventListener("pagehide", onPageHide);
      drop(scene);
      scene = null;
      el.remove();
    },
  };
  return handle;
}
