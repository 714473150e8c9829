/**
 * The comparison view for one log: variant panel, stacked synchronized plots from the
 * catalogue, the XY roll-pitch trajectory, a metrics table, the 3D view and the strobe
 * panel, and the toolbar (zoom/pan, play/step at a chosen speed, RMAX, panels, PNG/CSV
 * export, Share). One cursor drives the plots, the XY marker and the 3D boards.
 */
import uPlot from "uplot";
import { ApiError, type Api } from "../api/client";
import type { LogInfo, SeriesResponse, VariantsInfo } from "../api/types";
import { commit, notify, view, withBusy } from "../state/app";
import { toRecord, type VariantState, type ViewState } from "../state/permalink";
import { CATALOG, PEER_SERIES, RMAX, missingRequirement, seriesNeeded, visiblePanels, type PanelSpec } from "../plots/catalog";
import { createPanel, dashFor, type PanelData, type PanelHandle, type PanelInfo, type PanelLine } from "../plots/uplot-panel";
import { createXyPlot, type XyHandle } from "../plots/xy-plot";
import { compositePng, downloadCanvas } from "../plots/export-png";
import { CompareData, covers, fetchWindow, variantKey, type FetchRecord } from "./compare-data";
import { createVariantPanel, type VariantStatus } from "./params-panel";
import { fmtDuration, fmtNum, h } from "./dom";
import { createViewer3d, type Viewer3dInfo } from "./viewer3d";
import { createStrobePanel, type StrobeInfo } from "./strobe";
import { PlayClock, SPEEDS, snapSpeed, speedLabel } from "../state/playback";

export interface CompareContext {
  api: Api;
  info: VariantsInfo;
  goLibrary: () => void;
}

export interface CompareHook {
  plots: () => PanelInfo[];
  xy: () => { points: number[] } | null;
  fetches: () => FetchRecord[];
  lastFetch: () => FetchRecord | null;
  ready: () => boolean;
  fullRange: () => [number, number] | null;
  runs: () => { name: string; run_id: string | null; status: string }[];
  setWindow: (t0: number, t1: number) => void;
  view3d: () => Viewer3dInfo;
  strobe: () => StrobeInfo;
  playing: () => boolean;
}

const SYNC_KEY = "dizzy-compare";
const LOG_COLORS = ["#d62728", "#2ca02c", "#1f77b4"];
const PANEL_HEIGHT = 150;

export function mount(root: HTMLElement, ctx: CompareContext): { unmount: () => void; hook: CompareHook } {
  const { api } = ctx;
  let log: LogInfo | null = null;
  let data: CompareData | null = null;
  let full: [number, number] | null = null;
  let panels: PanelHandle[] = [];
  let xy: XyHandle | null = null;
  let panelSig = "";
  let ready = false;
  let fetchTimer: number | undefined;
  let playing = false;
  let lastWin = "";
  let disposed = false;
  const statuses = new Map<string, VariantStatus>();

  const title = h("div", { class: "log-title", testid: "log-title" }, "Loading…");
  const winText = h("span", { class: "win-text small", testid: "window-text" });
  const busyEl = h("span", { class: "busy-dot", testid: "compare-busy", hidden: true }, "computing…");
  const shareOut = h("input", { type: "text", readonly: true, class: "share-url", testid: "share-url", hidden: true, "aria-label": "share link" });
  const plotsEl = h("div", { class: "plots", testid: "plots" });
  const metricsEl = h("section", { class: "card metrics", testid: "metrics" });
  const xyHost = h("div", { class: "xy-host" });
  const panelChooser = h("details", { class: "card panel-chooser", testid: "panel-chooser" });
  const rmaxBox = h("input", { type: "checkbox", testid: "rmax-toggle", onchange: (e) => setUi({ rmax: (e.target as HTMLInputElement).checked }) });
  const xyBox = h("input", { type: "checkbox", testid: "xy-toggle", onchange: (e) => setUi({ xy: (e.target as HTMLInputElement).checked }) });
  const playBtn = h("button", { class: "ghost", testid: "play", title: "play/pause the cursor (space)", onclick: () => togglePlay() }, "▶");
  const speedSel = h("select", {
    testid: "play-speed", title: "playback speed (×1 = real time)", "aria-label": "playback speed",
    onchange: (e) => setUi({ speed: Number((e.target as HTMLSelectElement).value) }),
  }, ...SPEEDS.map((x) => h("option", { value: String(x) }, speedLabel(x))));
  const view3dBox = h("input", { type: "checkbox", testid: "view3d-toggle", onchange: (e) => setUi({ view3d: (e.target as HTMLInputElement).checked }) });
  const strobeBox = h("input", { type: "checkbox", testid: "strobe-toggle", onchange: (e) => setUi({ strobe: (e.target as HTMLInputElement).checked }) });
  const viewer = createViewer3d({
    api,
    camera: () => view.get().ui.camera,
    onCamera: (camera) => commit({ ...view.get(), ui: { ...view.get().ui, camera } }),
  });
  const strobe = createStrobePanel({ api, settings: () => view.get().ui, change: (patch) => setUi(patch) });
  const viewsRow = h("div", { class: "views-row", testid: "views-row" }, viewer.el, strobe.el);

  const variantPanel = createVariantPanel({
    info: ctx.info,
    variants: () => view.get().variants,
    status: (v) => statuses.get(variantKey(v)),
    change: (next) => commit({ ...view.get(), variants: next }, { push: true }),
  });

  const toolbar = h("div", { class: "toolbar", testid: "toolbar" },
    h("button", { class: "ghost", testid: "back-library", onclick: () => ctx.goLibrary() }, "← Library"),
    title, winText,
    h("span", { class: "spacer" }),
    h("button", { class: "ghost", title: "zoom in (+)", testid: "zoom-in", onclick: () => zoom(0.5) }, "+"),
    h("button", { class: "ghost", title: "zoom out (−)", testid: "zoom-out", onclick: () => zoom(2) }, "−"),
    h("button", { class: "ghost", title: "pan left (←)", onclick: () => pan(-0.25) }, "◀"),
    h("button", { class: "ghost", title: "pan right (→)", onclick: () => pan(0.25) }, "▶▶"),
    h("button", { class: "ghost", title: "whole log (Home / double-click)", testid: "reset-zoom", onclick: () => resetZoom() }, "⤢"),
    playBtn, speedSel,
    h("button", { class: "ghost", title: "step the cursor (. and ,)", testid: "step", onclick: () => step(1) }, "▶|"),
    h("label", { class: "small", title: "show rmat ×16384 (MatrixPilot's RMAX)" }, rmaxBox, " ×RMAX"),
    h("label", { class: "small" }, xyBox, " XY"),
    h("label", { class: "small", title: "3D view of the boards" }, view3dBox, " 3D"),
    h("label", { class: "small", title: "strobe: virtual long exposure of the heading" }, strobeBox, " Strobe"),
    h("button", { class: "ghost", testid: "export-png", onclick: () => exportPng() }, "PNG"),
    busyEl,
    h("button", { class: "primary", testid: "share", onclick: () => void share() }, "Share"),
    shareOut,
  );
  const page = h("div", { class: "compare", testid: "compare" },
    toolbar,
    h("div", { class: "compare-main" },
      h("aside", { class: "side" }, variantPanel.el, metricsEl, xyHost, panelChooser),
      h("div", { class: "compare-right" }, viewsRow, plotsEl)),
  );
  root.replaceChildren(page);

  const visibleWindow = (): [number, number] | null => {
    const s = view.get();
    if (!full) return null;
    return [s.t0 ?? full[0], s.t1 ?? full[1]];
  };

  const setWindow = (t0: number, t1: number) => {
    if (!full) return;
    const minSpan = Math.max(1e-3, (full[1] - full[0]) / 1e6);
    let a = t0;
    let b = t1;
    if (b - a < minSpan) { const m = (a + b) / 2; a = m - minSpan / 2; b = m + minSpan / 2; }
    const span = Math.min(b - a, full[1] - full[0]);
    if (a < full[0]) { a = full[0]; b = a + span; }
    if (b > full[1]) { b = full[1]; a = b - span; }
    const isFull = a <= full[0] && b >= full[1];
    commit({ ...view.get(), t0: isFull ? null : a, t1: isFull ? null : b });
  };
  const zoom = (f: number) => { const w = visibleWindow(); if (w) { const m = (w[0] + w[1]) / 2; const s = (w[1] - w[0]) * f / 2; setWindow(m - s, m + s); } };
  const pan = (f: number) => { const w = visibleWindow(); if (w) { const d = (w[1] - w[0]) * f; setWindow(w[0] + d, w[1] + d); } };
  const resetZoom = () => { if (full) setWindow(full[0], full[1]); };
  const setUi = (patch: Partial<ViewState["ui"]>) => commit({ ...view.get(), ui: { ...view.get().ui, ...patch } }, { push: true });
  const setCursor = (t: number | null) => { if (view.get().cursor !== t) commit({ ...view.get(), cursor: t }); };

  let cursorTimer: number | undefined;
  let hoverCursor: number | null = null;
  const onPanelCursor = (t: number | null) => {
    xy?.setCursor(t);
    if (t === null) return;
    viewer.setTime(t); // at once: the boards follow the hover, coalesced per frame
    window.clearTimeout(cursorTimer);
    cursorTimer = window.setTimeout(() => {
      // The panels already show a hovered cursor: remember it so onState does not move them.
      hoverCursor = Number(t.toPrecision(9));
      setCursor(hoverCursor);
    }, 250);
  };

  const step = (dir: number) => {
    const w = visibleWindow();
    if (!w) return;
    const dt = (w[1] - w[0]) / 200;
    const c = view.get().cursor ?? w[0];
    let next = c + dir * dt;
    if (next > w[1]) { pan(1); next = w[1] + dt; }
    if (next < w[0]) next = w[0];
    commit({ ...view.get(), cursor: next });
  };
  // Play: the cursor advances in log time at ui.speed × real time (wall-clock based), and
  // drives the plots, the XY marker and the 3D view through the one cursor state.
  const clock = new PlayClock();
  const togglePlay = () => {
    playing = !playing;
    playBtn.textContent = playing ? "❙❙" : "▶";
    if (!playing) return;
    const w0 = visibleWindow();
    if (!w0) { playing = false; playBtn.textContent = "▶"; return; }
    let start = view.get().cursor ?? w0[0];
    if (full && start >= full[1]) start = w0[0];
    clock.setSpeed(snapSpeed(view.get().ui.speed), performance.now());
    clock.start(start, performance.now());
    const tick = (now: number) => {
      if (!playing || disposed) return;
      const w = visibleWindow();
      if (w) {
        const speed = snapSpeed(view.get().ui.speed);
        if (clock.rate !== speed) clock.setSpeed(speed, now); // changed while playing: no jump
        let next = clock.at(now);
        if (full && next >= full[1]) { next = full[1]; commit({ ...view.get(), cursor: next }); togglePlay(); return; }
        if (next > w[1]) { const span = w[1] - w[0]; setWindow(next - 0.02 * span, next + 0.98 * span); }
        else if (next < w[0]) { const span = w[1] - w[0]; setWindow(next, next + span); }
        commit({ ...view.get(), cursor: next });
      }
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  };

  const plotWidth = () => Math.max(320, plotsEl.clientWidth - 24);

  // ---- panels -------------------------------------------------------------------
  const rebuildPanels = () => {
    for (const p of panels) p.destroy();
    panels = [];
    const s = view.get();
    for (const spec of visiblePanels(s.panels)) {
      const p = createPanel(spec, {
        syncKey: SYNC_KEY, width: plotWidth(), height: PANEL_HEIGHT,
        onWindow: setWindow, onCursor: onPanelCursor,
        fullRange: () => full ?? [0, 1],
        yNote: s.ui.rmax && spec.rmaxScalable ? `×${RMAX}` : undefined,
      });
      panels.push(p);
      plotsEl.append(p.el);
    }
    xy?.destroy();
    xy = null;
    if (s.ui.xy) {
      xy = createXyPlot(300);
      xyHost.replaceChildren(xy.el);
    } else xyHost.replaceChildren();
    renderChooser();
  };

  const renderChooser = () => {
    const s = view.get();
    const shown = new Set(visiblePanels(s.panels).map((p) => p.id));
    panelChooser.replaceChildren(
      h("summary", {}, `Panels (${shown.size}/${CATALOG.length})`),
      ...CATALOG.map((spec) => h("label", { class: "chooser-item", title: spec.absentReason },
        h("input", {
          type: "checkbox", checked: shown.has(spec.id), testid: `show-${spec.id}`,
          onchange: (e) => {
            const on = (e.target as HTMLInputElement).checked;
            const ids = CATALOG.filter((c) => (c.id === spec.id ? on : shown.has(c.id))).map((c) => c.id);
            commit({ ...view.get(), panels: ids }, { push: true });
          },
        }), ` ${spec.title}`)),
    );
  };

  const joinRuns = (resps: SeriesResponse[], names: string[]): { t: number[]; cols: (number | null)[][] } | null => {
    if (!resps.length) return null;
    const t = resps[0].t;
    const same = resps.every((r) => r.t.length === t.length && r.t[0] === t[0] && r.t[r.t.length - 1] === t[t.length - 1]);
    if (same) return { t, cols: resps.flatMap((r) => names.map((n) => r.series[n] ?? new Array<null>(t.length).fill(null))) };
    const tables = resps.map((r) => [r.t, ...names.map((n) => r.series[n] ?? new Array<null>(r.t.length).fill(null))]) as uPlot.AlignedData[];
    const joined = uPlot.join(tables);
    return { t: Array.from(joined[0] as ArrayLike<number>), cols: joined.slice(1).map((c) => Array.from(c as ArrayLike<number | null>)) };
  };

  const panelData = (spec: PanelSpec, variants: VariantState[], runNames: string[]): { data: PanelData | null; absent: string | null; lacking?: boolean } => {
    if (!log || !data?.current) return { data: null, absent: "loading…" };
    const missing = missingRequirement(spec, log);
    if (missing) return { data: null, absent: missing };
    const s = view.get();
    const k = s.ui.rmax && spec.rmaxScalable ? RMAX : 1;
    const scale = (vals: (number | null)[]) => (k === 1 ? vals : vals.map((x) => (x === null ? null : x * k)));
    const cur = data.current;
    if (spec.source === "log") {
      const resp = cur.log;
      const present = spec.series.filter((n) => resp?.series[n]);
      if (!resp || !present.length) return { data: null, absent: spec.absentReason };
      const lines: PanelLine[] = spec.series.map((n, i) => ({
        label: spec.labels?.[i] ?? n, group: "", short: spec.labels?.[i] ?? n, color: LOG_COLORS[i % LOG_COLORS.length],
        values: scale(resp.series[n] ?? new Array<null>(resp.t.length).fill(null)),
      }));
      return { data: { t: resp.t, lines }, absent: null };
    }
    const withRuns = variants.filter((v) => { const st = statuses.get(variantKey(v)); return st?.state === "ok" && runIdOf(v) && cur.runs.has(runIdOf(v)!); });
    if (!variants.length) return { data: null, absent: "add a variant to replay this log" };
    if (!withRuns.length) {
      const anyPending = variants.some((v) => statuses.get(variantKey(v))?.state !== "error");
      return { data: null, absent: anyPending ? "computing the runs…" : "no variant could be run (see the variant panel)" };
    }
    // Peers and the DCM compute different series: draw the variants that have this panel's.
    const having = withRuns.filter((v) => hasAny(v, spec.series));
    if (!having.length) {
      return { data: null, lacking: true, absent: `not computed by ${withRuns.map((v) => v.name).join(", ")} (${spec.series.join(", ")} ${spec.series.length > 1 ? "are" : "is"} not among their series)` };
    }
    const used = spec.sameForAllVariants ? having.slice(0, 1) : having;
    const resps = used.map((v) => cur.runs.get(runIdOf(v)!)!);
    if (!spec.series.some((n) => resps.some((r) => r.series[n]))) {
      return spec.onlyWhenPresent ? { data: null, lacking: true, absent: "none of the variants computes these series" } : { data: null, absent: spec.absentReason };
    }
    const joined = joinRuns(resps, runNames);
    if (!joined) return { data: null, absent: spec.absentReason };
    const lines: PanelLine[] = [];
    used.forEach((v, vi) => spec.series.forEach((n, si) => {
      const col = joined.cols[vi * runNames.length + runNames.indexOf(n)];
      const label = spec.labels?.[si] ?? n;
      lines.push({
        label: spec.sameForAllVariants ? label : `${v.name} ${label}`,
        group: spec.sameForAllVariants ? "" : v.name,
        short: spec.series.length > 1 || spec.sameForAllVariants ? label : "",
        color: spec.sameForAllVariants ? "#888888" : v.color,
        dash: spec.series.length > 1 ? dashFor(si) : undefined,
        values: scale(col),
      });
    }));
    return { data: { t: joined.t, lines }, absent: null };
  };

  const runIdOf = (v: VariantState): string | null => data?.run(v).info?.run_id ?? null;
  /** The series a variant's run serves (null: not known, a server before peers: all). */
  const seriesOf = (v: VariantState): Set<string> | null => {
    const names = data?.run(v).info?.series;
    return names ? new Set(names) : null;
  };
  const hasAny = (v: VariantState, names: string[]) => { const have = seriesOf(v); return !have || names.some((n) => have.has(n)); };

  // ---- 3D view and strobe ------------------------------------------------------------
  const readyVariants = () => view.get().variants.filter((v) => statuses.get(variantKey(v))?.state === "ok" && runIdOf(v));
  const updateViews = () => {
    const s = view.get();
    viewer.el.hidden = !s.ui.view3d;
    strobe.el.hidden = !s.ui.strobe;
    viewsRow.hidden = !s.ui.view3d && !s.ui.strobe;
    if (!log) return;
    if (s.ui.view3d) {
      const bodies = readyVariants().map((v) => ({ runId: runIdOf(v)!, label: v.name, color: v.color }));
      const settled = s.variants.every((v) => statuses.get(variantKey(v))?.state !== "pending");
      // Wait until every run settled: one scene for the whole set, not one per run arriving.
      if (settled) viewer.setBodies(log.id, bodies, s.cursor ?? visibleWindow()?.[0] ?? null);
    } else viewer.setBodies(log.id, [], null);
    if (s.ui.strobe) {
      const w = visibleWindow();
      const zoomed = s.t0 !== null && s.t1 !== null && w ? w : null;
      strobe.update(log, s.variants.map((v) => ({ name: v.name, color: v.color, runId: statuses.get(variantKey(v))?.state === "ok" ? runIdOf(v) : null })), zoomed);
    }
  };

  const renderPanels = () => {
    const s = view.get();
    const { runNames } = namesToFetch();
    const w = visibleWindow();
    for (const p of panels) {
      const { data: d, absent, lacking } = panelData(p.spec, s.variants, runNames);
      p.setData(d, absent);
      // A peer-only panel none of the variants has is left out rather than explained.
      p.el.hidden = !!lacking && !!p.spec.onlyWhenPresent;
      if (w) p.setWindow(w[0], w[1]);
    }
    if (xy && data?.current) {
      const traces = s.variants.filter((v) => runIdOf(v) && data!.current!.runs.has(runIdOf(v)!)).map((v) => {
        const r = data!.current!.runs.get(runIdOf(v)!)!;
        const k = s.ui.rmax ? RMAX : 1;
        const sc = (a: (number | null)[] | null | undefined) => (a ?? []).map((x) => (x === null ? null : x * k));
        return { label: v.name, color: v.color, t: r.t, x: sc(r.series.r6), y: sc(r.series.r7) };
      });
      xy.setTraces(traces, w, s.ui.rmax ? RMAX : 1);
      xy.setCursor(s.cursor);
    }
    for (const p of panels) p.setCursor(s.cursor);
    updateReady();
  };

  const updateReady = () => {
    const s = view.get();
    const settled = s.variants.every((v) => { const st = statuses.get(variantKey(v)); return st && st.state !== "pending"; });
    const okRuns = s.variants.filter((v) => statuses.get(variantKey(v))?.state === "ok").map((v) => runIdOf(v));
    const fetchedAll = !!data?.current && okRuns.every((id) => id && data!.current!.runs.has(id));
    const drawn = panels.every((p) => { const i = p.info(); return i.absent ? !/computing|loading/.test(i.absent) : i.seriesLengths.some((n) => n > 0); });
    const now = settled && fetchedAll && drawn && panels.length > 0;
    if (now && !ready) {
      // uPlot paints in its next commit: mark once that frame is out.
      requestAnimationFrame(() => {
        if (!ready || disposed) return;
        performance.mark("dizzy:all-plots-drawn");
        document.documentElement.dataset.plotsReady = "1";
        viewer.start(); // the 3D page loads after the plots' first paint
      });
    }
    if (!now) delete document.documentElement.dataset.plotsReady;
    ready = now;
    busyEl.hidden = settled;
  };

  const namesToFetch = () => {
    const s = view.get();
    const need = seriesNeeded(visiblePanels(s.panels));
    const truthOnly = new Set(["tilt_err_deg", "heading_err_deg"]);
    const runNames = need.run.filter((n) => log?.has_truth || !truthOnly.has(n));
    const cols = new Set(log?.columns ?? []);
    const logNames = need.log.filter((n) => cols.has(n));
    return { runNames, logNames };
  };

  // ---- fetching -----------------------------------------------------------------
  const scheduleFetch = (immediate = false) => {
    window.clearTimeout(fetchTimer);
    if (immediate) void doFetch();
    else fetchTimer = window.setTimeout(() => void doFetch(), 120);
  };

  const doFetch = async () => {
    if (!data || !full || disposed) return;
    const w = visibleWindow()!;
    const [f0, f1] = fetchWindow(w[0], w[1], full);
    const px = plotWidth();
    const maxPoints = Math.min(5000, Math.max(200, Math.round(px * (f1 - f0) / (w[1] - w[0]))));
    const s = view.get();
    const runIds = s.variants.map(runIdOf).filter((x): x is string => !!x);
    const { runNames, logNames } = namesToFetch();
    // Ask each run only for the series it has (an unknown name is a 422).
    const namesFor = (id: string) => {
      const v = s.variants.find((x) => runIdOf(x) === id);
      const have = v ? seriesOf(v) : null;
      const names = runNames.filter((n) => (have ? have.has(n) : !PEER_SERIES.has(n)));
      return names.length ? names : ["r6", "r7"];
    };
    try {
      const got = await withBusy(data.fetch(f0, f1, maxPoints, logNames, [...new Set(runIds)], namesFor));
      if (got) renderPanels();
    } catch (err) {
      notify(`Could not load the plot data: ${(err as Error).message}`);
    }
  };

  const needFetch = (): boolean => {
    if (!data?.current || !full) return true;
    const w = visibleWindow()!;
    const cur = data.current;
    const runIds = view.get().variants.map(runIdOf).filter((x): x is string => !!x);
    if (runIds.some((id) => !cur.runs.has(id))) return true;
    const n = cur.log?.n_total ?? [...cur.runs.values()][0]?.n_total;
    return !covers({ t0: cur.t0, t1: cur.t1, maxPoints: cur.maxPoints, nTotal: n }, w[0], w[1], plotWidth(), full);
  };

  // ---- runs ---------------------------------------------------------------------
  const ensureRuns = () => {
    if (!data) return;
    const d = data;
    for (const v of view.get().variants) {
      const key = variantKey(v);
      if (statuses.has(key)) continue;
      statuses.set(key, { state: "pending" });
      const entry = d.run(v);
      withBusy(entry.promise).then((info) => {
        statuses.set(key, { state: "ok", cached: info.cached });
        if (disposed || d !== data) return;
        variantPanel.render();
        updateViews();
        scheduleFetch(true);
        void d.metrics(entry).then(() => renderMetrics());
      }, (err: unknown) => {
        const e = err instanceof ApiError ? err : null;
        statuses.set(key, { state: "error", message: e ? e.describe() : String(err), field: e?.field ?? null });
        if (disposed || d !== data) return;
        variantPanel.render();
        renderPanels();
        updateViews();
      });
    }
    variantPanel.render();
    updateReady();
  };

  const renderMetrics = () => {
    const s = view.get();
    const cols: [keyof NonNullable<import("../api/types").RunMetrics>, string][] = [
      ["tilt_rmse_deg", "tilt RMSE °"], ["tilt_max_deg", "tilt max °"], ["heading_rmse_deg", "heading RMSE °"],
      ["heading_max_deg", "heading max °"], ["recover_s", "recover s"],
    ];
    const rows = s.variants.map((v) => {
      const entry = data?.run(v);
      const m = entry?.metrics;
      const id = entry?.info?.run_id;
      return h("tr", { testid: "metrics-row", "data-variant": v.name },
        h("td", {}, h("span", { class: "swatch", style: `background:${v.color}` }), v.name),
        ...cols.map(([k]) => h("td", { class: "num", "data-metric": k }, m ? (m[k] === null || m[k] === undefined ? "—" : fmtNum(m[k])) : "…")),
        h("td", {}, id ? h("a", { href: api.runCsvUrl(id), download: `${log?.name ?? "log"}-${v.name}.csv`, testid: "csv-link" }, "CSV") : ""));
    });
    metricsEl.replaceChildren(
      h("h2", {}, "Metrics"),
      h("table", { class: "metrics-table", testid: "metrics-table" },
        h("thead", {}, h("tr", {}, h("th", {}, "variant"), ...cols.map(([, label]) => h("th", {}, label)), h("th", {}, "run"))),
        h("tbody", {}, ...rows)),
      spinEndNote(),
      ...(log && !log.has_truth ? [h("p", { class: "small muted" }, "This log has no ground truth: error metrics are not available.")] : []),
    );
  };

  const spinEndNote = () => {
    const m = view.get().variants.map((v) => data?.run(v).metrics?.spin_end_s).find((x) => x !== null && x !== undefined);
    return h("p", { class: "small muted" }, m !== undefined ? `Recovery is timed from the end of the last spin, t = ${fmtNum(m, 1)} s (tilt error back under 2°).` : "");
  };

  // ---- load a log -----------------------------------------------------------------
  const loadLog = async (id: string) => {
    data?.dispose();
    data = null;
    full = null;
    log = null;
    statuses.clear();
    title.textContent = "Loading…";
    try {
      log = await api.getLog(id);
    } catch (err) {
      title.textContent = "";
      plotsEl.replaceChildren(h("p", { class: "error", testid: "log-error" }, `Cannot open log ${id}: ${(err as Error).message}`));
      return;
    }
    if (disposed || view.get().log_id !== id) return;
    data = new CompareData(api, log);
    title.replaceChildren(h("strong", {}, log.name), h("span", { class: "small muted" },
      ` ${fmtDuration(log.duration_s)} · ${Math.round(log.rate_hz)} Hz · ${log.sensors.join(", ")} · truth ${log.has_truth ? "yes" : "no"}`));
    if (log.warnings.length) notify(...log.warnings.map((w) => `${log!.name}: ${w}`));
    ensureRuns();
    renderMetrics();
    // The log's time range: one tiny request (LogInfo has duration but no start time).
    const probe = log.columns.find((c) => c !== "t") ?? "t";
    try {
      const r = await api.logSeries(log.id, { names: [probe], maxPoints: 2 });
      full = r.t.length ? [r.t[0], r.t[r.t.length - 1]] : [r.t0, r.t1];
    } catch {
      full = [0, log.duration_s];
    }
    if (disposed || !data) return;
    rebuildPanels();
    applyWindow();
    scheduleFetch(true);
    updateViews();
  };

  const applyWindow = () => {
    const w = visibleWindow();
    if (!w) return;
    winText.textContent = `${w[0].toFixed(2)} – ${w[1].toFixed(2)} s (${fmtDuration(w[1] - w[0])})`;
    for (const p of panels) p.setWindow(w[0], w[1]);
    if (xy && data?.current) renderXyOnly();
  };
  const renderXyOnly = () => renderPanelsLight();
  const renderPanelsLight = () => {
    const s = view.get();
    if (!xy || !data?.current) return;
    const w = visibleWindow();
    const traces = s.variants.filter((v) => runIdOf(v) && data!.current!.runs.has(runIdOf(v)!)).map((v) => {
      const r = data!.current!.runs.get(runIdOf(v)!)!;
      const k = s.ui.rmax ? RMAX : 1;
      const sc = (a: (number | null)[] | null | undefined) => (a ?? []).map((x) => (x === null ? null : x * k));
      return { label: v.name, color: v.color, t: r.t, x: sc(r.series.r6), y: sc(r.series.r7) };
    });
    xy.setTraces(traces, w, s.ui.rmax ? RMAX : 1);
  };

  // ---- state changes --------------------------------------------------------------
  let prev: ViewState | null = null;
  const onState = (s: ViewState) => {
    const p = prev;
    prev = s;
    rmaxBox.checked = s.ui.rmax;
    xyBox.checked = s.ui.xy;
    view3dBox.checked = s.ui.view3d;
    strobeBox.checked = s.ui.strobe;
    speedSel.value = String(snapSpeed(s.ui.speed));
    if (!s.log_id) return;
    if (!p || p.log_id !== s.log_id || !log) {
      void loadLog(s.log_id);
      return;
    }
    const keys = (x: ViewState) => x.variants.map((v) => `${variantKey(v)}|${v.name}|${v.color}`).join(";");
    const sig = `${JSON.stringify(s.panels)}|${s.ui.rmax}|${s.ui.xy}`;
    if (sig !== panelSig) {
      panelSig = sig;
      if (full) { rebuildPanels(); renderPanels(); }
    }
    if (keys(p) !== keys(s)) {
      ensureRuns();
      renderMetrics();
      renderPanels();
      if (needFetch()) scheduleFetch(true);
    }
    const win = `${s.t0}|${s.t1}`;
    if (win !== lastWin) {
      lastWin = win;
      applyWindow();
      if (needFetch()) scheduleFetch();
    }
    if (p.cursor !== s.cursor && s.cursor !== hoverCursor) {
      for (const panel of panels) panel.setCursor(s.cursor);
      xy?.setCursor(s.cursor);
    }
    if (p.cursor !== s.cursor && s.cursor !== null) viewer.setTime(s.cursor);
    const viewsSig = (x: ViewState) => JSON.stringify([x.ui.view3d, x.ui.strobe, x.ui.strobe_refs, x.ui.strobe_ref, x.ui.strobe_win, x.t0, x.t1, keys(x)]);
    if (viewsSig(p) !== viewsSig(s)) updateViews();
  };
  panelSig = `${JSON.stringify(view.get().panels)}|${view.get().ui.rmax}|${view.get().ui.xy}`;
  lastWin = `${view.get().t0}|${view.get().t1}`;
  const unsub = view.subscribe((s) => onState(s));
  onState(view.get());

  // ---- share / export / keys / resize -----------------------------------------------
  const share = async () => {
    try {
      if (view.get().ui.view3d) await viewer.syncCamera(); // the camera the user left the 3D view at
      const res = await withBusy(api.createView(toRecord(view.get())));
      const url = new URL(api.url(res.url), location.origin).href; // res.url is "/s/<slug>"
      shareOut.hidden = false;
      shareOut.value = url;
      shareOut.select();
      try {
        await navigator.clipboard.writeText(url);
        notify(`Link copied: ${url}`);
      } catch {
        notify(`Share link (copy it from the box): ${url}`);
      }
    } catch (err) {
      notify(`Could not share: ${(err as Error).message}`);
    }
  };

  const exportPng = () => {
    const style = getComputedStyle(document.documentElement);
    const items = panels.flatMap((p) => { const c = p.canvas(); return c ? [{ title: p.spec.title, canvas: c }] : []; });
    if (xy) items.push({ title: "Roll-pitch trajectory r6 vs r7", canvas: xy.canvas() });
    const png = compositePng(items, view.get().variants.map((v) => ({ label: v.name, color: v.color })),
      style.getPropertyValue("--bg").trim() || "#fff", style.getPropertyValue("--fg").trim() || "#000");
    downloadCanvas(png, `dizzy-${log?.name ?? "plots"}.png`);
  };

  const onKey = (e: KeyboardEvent) => {
    const t = e.target as HTMLElement;
    if (t && (t.tagName === "INPUT" || t.tagName === "SELECT" || t.tagName === "TEXTAREA")) return;
    const actions: Record<string, () => void> = {
      "+": () => zoom(0.5), "=": () => zoom(0.5), "-": () => zoom(2), _: () => zoom(2),
      ArrowLeft: () => pan(-0.25), ArrowRight: () => pan(0.25), Home: () => resetZoom(),
      " ": () => togglePlay(), ".": () => step(1), ",": () => step(-1),
    };
    const fn = actions[e.key];
    if (fn && !e.ctrlKey && !e.metaKey && !e.altKey) { e.preventDefault(); fn(); }
  };
  document.addEventListener("keydown", onKey);

  let resizeTimer: number | undefined;
  const onResize = () => {
    window.clearTimeout(resizeTimer);
    resizeTimer = window.setTimeout(() => {
      for (const p of panels) p.resize(plotWidth());
      if (needFetch()) scheduleFetch();
    }, 100);
  };
  window.addEventListener("resize", onResize);

  const hook: CompareHook = {
    plots: () => panels.map((p) => p.info()),
    xy: () => xy?.info() ?? null,
    fetches: () => [...(data?.fetches ?? [])],
    lastFetch: () => data?.fetches[data.fetches.length - 1] ?? null,
    ready: () => ready,
    fullRange: () => full,
    runs: () => view.get().variants.map((v) => ({ name: v.name, run_id: runIdOf(v), status: statuses.get(variantKey(v))?.state ?? "none" })),
    setWindow,
    view3d: () => viewer.info(),
    strobe: () => strobe.info(),
    playing: () => playing,
  };

  return {
    hook,
    unmount: () => {
      disposed = true;
      playing = false;
      unsub();
      data?.dispose();
      viewer.destroy();
      strobe.destroy();
      window.clearTimeout(fetchTimer);
      document.removeEventListener("keydown", onKey);
      window.removeEventListener("resize", onResize);
      for (const p of panels) p.destroy();
      delete document.documentElement.dataset.plotsReady;
      root.replaceChildren();
    },
  };
}
