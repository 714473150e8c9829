/**
 * Boot: theme, routing (library at `/`, comparison at `/#v=1&log=…`, shared views at
 * `/s/{slug}`), the notice bar, and the read-only test hook `window.__dizzy`.
 */
import "./style.css";
import { Api, appBase } from "./api/client";
import type { LogInfo } from "./api/types";
import { busy, commit, decodeOptions, notices, notify, stateFromHash, variantsInfo, view } from "./state/app";
import { emptyState, sanitize, PALETTE, type ViewState } from "./state/permalink";
import { mount as mountLibrary } from "./views/upload";
import { mount as mountCompare, type CompareHook } from "./views/compare";
import { h } from "./views/dom";

const BASE = appBase(location.pathname); // "" at the server's root, "/prefix" behind a proxy
const ROOT = `${BASE}/`;
const api = new Api(BASE);
const app = document.getElementById("app")!;

// ---- theme --------------------------------------------------------------------------
const THEME_KEY = "dizzy.theme";
function applyTheme(theme: string | null): void {
  if (theme === "light" || theme === "dark") document.documentElement.dataset.theme = theme;
  else delete document.documentElement.dataset.theme;
}
applyTheme(localStorage.getItem(THEME_KEY));
const themeBtn = h("button", {
  class: "ghost", testid: "theme-toggle", title: "light / dark / system theme",
  onclick: () => {
    const cur = document.documentElement.dataset.theme ?? "system";
    const next = cur === "system" ? "dark" : cur === "dark" ? "light" : "system";
    if (next === "system") localStorage.removeItem(THEME_KEY); else localStorage.setItem(THEME_KEY, next);
    applyTheme(next === "system" ? null : next);
    themeBtn.textContent = `theme: ${next}`;
    // Plots read colours at build time: rebuild them.
    if (mode === "compare") { mode = null; show("compare"); }
  },
}, `theme: ${document.documentElement.dataset.theme ?? "system"}`);

// ---- chrome -------------------------------------------------------------------------
const noticeBar = h("div", { class: "notices", testid: "notices", hidden: true });
const banner = h("div", { class: "banner", testid: "version-banner", hidden: true });
const busyBadge = h("span", { class: "busy-badge", testid: "busy", hidden: true }, "working…");
const versionEl = h("span", { class: "small muted", testid: "server-version" });
const main = h("main", { class: "main" });
app.replaceChildren(
  h("header", { class: "topbar" },
    h("a", { href: ROOT, class: "brand", onclick: (e: Event) => { e.preventDefault(); goLibrary(); } }, "Dizzy"),
    h("span", { class: "muted small tagline" }, "replay IMU logs through MatrixPilot DCM variants"),
    h("span", { class: "spacer" }), busyBadge, versionEl, themeBtn),
  banner, noticeBar, main);

notices.subscribe((list) => {
  noticeBar.hidden = list.length === 0;
  noticeBar.replaceChildren(
    ...list.slice(-6).map((m) => h("div", { class: "notice", testid: "notice" }, m)),
    h("button", { class: "ghost small", testid: "dismiss-notices", onclick: () => notices.set([]) }, "dismiss"));
});
busy.subscribe((n) => { busyBadge.hidden = n <= 0; });

// ---- routing ------------------------------------------------------------------------
let unmount: (() => void) | null = null;
let compareHook: CompareHook | null = null;
let mode: "library" | "compare" | null = null;

function show(next: "library" | "compare"): void {
  if (mode === next && next === "compare") return;
  const info = variantsInfo.get();
  if (!info) return; // still booting: boot() routes once the server answered
  unmount?.();
  unmount = null;
  compareHook = null;
  mode = next;
  if (next === "library") {
    unmount = mountLibrary(main, { api, openLog });
  } else {
    const m = mountCompare(main, { api, info, goLibrary });
    unmount = m.unmount;
    compareHook = m.hook;
  }
}

function defaultVariants(): ViewState["variants"] {
  const names = (variantsInfo.get()?.presets ?? []).map((p) => p.name);
  const pick = ["baseline", "full"].filter((n) => names.includes(n));
  return (pick.length ? pick : names.slice(0, 1)).map((preset, i) => ({ name: preset, preset, overrides: {}, color: PALETTE[i] }));
}

function openLog(log: LogInfo): void {
  banner.hidden = true;
  commit({ ...emptyState(), log_id: log.id, variants: defaultVariants() }, { push: true, path: ROOT });
  show("compare");
}

function goLibrary(): void {
  if (location.pathname !== ROOT || location.hash) history.pushState(null, "", ROOT);
  banner.hidden = true;
  view.set(emptyState());
  show("library");
}

async function route(): Promise<void> {
  const slug = /\/s\/([^/]+)\/?$/.exec(location.pathname.slice(BASE.length))?.[1];
  const fromHash = location.hash.length > 1 ? stateFromHash() : null;
  if (slug && !fromHash?.state.log_id) {
    try {
      const rec = await api.getView(decodeURIComponent(slug));
      const dec = sanitize(rec.state, decodeOptions());
      notify(...dec.notices);
      banner.hidden = !rec.version_changed;
      banner.textContent = rec.version_changed
        ? `This view was shared with estimator version ${rec.version}; this server runs ${rec.current_version}. The runs are recomputed with the current estimator, so numbers may differ.`
        : "";
      commit(dec.state);
      show(dec.state.log_id ? "compare" : "library");
    } catch (err) {
      notify(`Cannot open the shared view "${slug}": ${(err as Error).message}`);
      show("library");
    }
    return;
  }
  if (fromHash && fromHash.state.log_id) {
    notify(...fromHash.notices);
    view.set(fromHash.state);
    show("compare");
    return;
  }
  if (fromHash?.notices.length) notify(...fromHash.notices);
  view.set(emptyState());
  show("library");
}

window.addEventListener("popstate", () => {
  if (!variantsInfo.get()) return; // boot() has not routed yet; it will read the URL
  // Back/forward: the URL is the state.
  const slug = /^\/s\//.test(location.pathname);
  if (!slug && location.hash.length > 1) {
    const dec = stateFromHash();
    if (dec.state.log_id) {
      notify(...dec.notices);
      view.set(dec.state);
      if (mode !== "compare") show("compare");
      return;
    }
  }
  void route();
});

// ---- test hook (read-only) ------------------------------------------------------------
declare global {
  interface Window {
    __dizzy: Record<string, unknown>;
  }
}
window.__dizzy = {
  mode: () => mode,
  state: () => JSON.parse(JSON.stringify(view.get())) as ViewState,
  plots: () => compareHook?.plots() ?? [],
  xy: () => compareHook?.xy() ?? null,
  fetches: () => compareHook?.fetches() ?? [],
  lastFetch: () => compareHook?.lastFetch() ?? null,
  ready: () => compareHook?.ready() ?? false,
  fullRange: () => compareHook?.fullRange() ?? null,
  runs: () => compareHook?.runs() ?? [],
  setWindow: (t0: number, t1: number) => compareHook?.setWindow(t0, t1),
  view3d: () => compareHook?.view3d() ?? null,
  strobe: () => compareHook?.strobe() ?? null,
  playing: () => compareHook?.playing() ?? false,
  notices: () => notices.get(),
};

// ---- boot -----------------------------------------------------------------------------
async function boot(): Promise<void> {
  main.replaceChildren(h("p", { class: "muted" }, "Connecting to the server…"));
  try {
    const info = await api.variants();
    variantsInfo.set(info);
    versionEl.textContent = `estimator ${info.version}`;
  } catch (err) {
    main.replaceChildren(h("p", { class: "error", testid: "boot-error" }, `Cannot reach the Dizzy server: ${(err as Error).message}`));
    return;
  }
  await route();
}
void boot();
