/**
 * The strobe panel: each variant's virtual long exposure (`GET /api/strobe`) for a window
 * (the zoom window, or one the user pins), flashing at north or at N/E/S/W, measured with
 * the truth, the magnetometer or another variant. One disk per variant (plus the
 * reference's own pattern) and a table: mean lag in ° and ms, spread, flash count. The
 * settings are part of the view state (`ui.strobe_*`), so a permalink reproduces them.
 */
import { ApiError, type Api, type StrobeQuery } from "../api/client";
import type { LogInfo, StrobeResponse } from "../api/types";
import type { StrobeRefs, UiState } from "../state/permalink";
import { drawStrobeDisk } from "../plots/strobe-disk";
import { fmtNum, h } from "./dom";

export interface StrobeVariant {
  name: string;
  color: string;
  /** null while the run is not ready (or failed). */
  runId: string | null;
}

export type StrobeSettings = Pick<UiState, "strobe_refs" | "strobe_ref" | "strobe_win">;

export interface StrobeContext {
  api: Api;
  settings: () => StrobeSettings;
  change: (patch: Partial<StrobeSettings>) => void;
}

export interface StrobeRowInfo {
  name: string;
  mean_lag_deg: number | null;
  mean_lag_ms: number | null;
  spread_deg: number | null;
  n_flashes: number;
}

export interface StrobeInfo {
  state: "idle" | "loading" | "ok" | "message";
  message: string | null;
  reference_label: string | null;
  query: StrobeQuery | null;
  rows: StrobeRowInfo[];
  fetches: number;
}

export interface StrobeHandle {
  readonly el: HTMLElement;
  update(log: LogInfo, variants: StrobeVariant[], zoom: [number, number] | null): void;
  info(): StrobeInfo;
  destroy(): void;
}

export const REFS_DEG: Record<StrobeRefs, number[]> = { n: [0], nesw: [0, 90, 180, 270] };
const DISK_PX = 150;

/**
 * What to ask the server for, from the settings and the view (pure).
 * Returns null (and why) when there is nothing to ask yet.
 */
/** "-0.0" -> "0.0" (a lag that rounds to zero has no sign). */
export function noMinusZero(text: string): string {
  return text.replace(/^-(0(\.0*)?)$/, "$1");
}

export function strobeQuery(s: StrobeSettings, log: Pick<LogInfo, "has_truth">, variants: StrobeVariant[], zoom: [number, number] | null): { query: StrobeQuery | null; why: string | null; note: string | null } {
  const ready = variants.filter((v) => v.runId);
  if (!variants.length) return { query: null, why: "add a variant to strobe it", note: null };
  if (!ready.length) return { query: null, why: "waiting for the variants' runs…", note: null };
  let reference = s.strobe_ref === "auto" ? (log.has_truth ? "truth" : "mag") : s.strobe_ref;
  let note: string | null = null;
  if (reference === "truth" && !log.has_truth) { reference = "mag"; note = "this log has no ground truth: measured with the magnetometer"; }
  if (reference.startsWith("v:")) {
    const name = reference.slice(2);
    const ref = variants.find((v) => v.name === name);
    if (!ref?.runId) {
      reference = log.has_truth ? "truth" : "mag";
      note = ref ? `variant "${name}" is not ready: measured with the ${reference === "truth" ? "truth" : "magnetometer"}` : `no variant "${name}": measured with the ${reference === "truth" ? "truth" : "magnetometer"}`;
    } else reference = `run:${ref.runId}`;
  }
  const win = s.strobe_win ?? zoom;
  return {
    query: { runIds: [...new Set(ready.map((v) => v.runId!))], t0: win ? win[0] : null, t1: win ? win[1] : null, refsDeg: REFS_DEG[s.strobe_refs], reference },
    why: null, note,
  };
}

export function createStrobePanel(ctx: StrobeContext): StrobeHandle {
  const refsSel = h("select", { testid: "strobe-refs", title: "headings that fire a flash", onchange: (e) => ctx.change({ strobe_refs: (e.target as HTMLSelectElement).value as StrobeRefs }) },
    h("option", { value: "n" }, "N only"), h("option", { value: "nesw" }, "N E S W"));
  const refSel = h("select", { testid: "strobe-reference", title: "what the flash angles are measured with", onchange: (e) => ctx.change({ strobe_ref: (e.target as HTMLSelectElement).value }) });
  const follow = h("input", {
    type: "checkbox", testid: "strobe-follow", checked: true,
    onchange: (e) => ctx.change({ strobe_win: (e.target as HTMLInputElement).checked ? null : lastZoom() }),
  });
  const t0In = h("input", { type: "number", step: "any", class: "strobe-t", testid: "strobe-t0", "aria-label": "strobe window start, s" });
  const t1In = h("input", { type: "number", step: "any", class: "strobe-t", testid: "strobe-t1", "aria-label": "strobe window end, s" });
  const onWin = () => {
    const a = Number(t0In.value);
    const b = Number(t1In.value);
    if (t0In.value !== "" && t1In.value !== "" && Number.isFinite(a) && Number.isFinite(b) && b > a) ctx.change({ strobe_win: [a, b] });
  };
  t0In.addEventListener("change", onWin);
  t1In.addEventListener("change", onWin);
  const refLabel = h("span", { class: "small muted", testid: "strobe-reference-label" });
  const message = h("p", { class: "panel-absent", testid: "strobe-message", hidden: true });
  const disks = h("div", { class: "strobe-disks", testid: "strobe-disks" });
  const table = h("table", { class: "metrics-table strobe-table", testid: "strobe-table" });
  const el = h("section", { class: "panel strobe", testid: "strobe" },
    h("header", { class: "panel-head" }, h("h3", {}, "Strobe (virtual long exposure)"), refLabel),
    h("div", { class: "strobe-controls small" },
      h("label", {}, "flash at ", refsSel), h("label", {}, " measured with ", refSel),
      h("label", { title: "use the plots' zoom window" }, follow, " zoom window"), t0In, "–", t1In, " s"),
    message, h("div", { class: "strobe-body" }, disks, table));

  let log: LogInfo | null = null;
  let variants: StrobeVariant[] = [];
  let zoom: [number, number] | null = null;
  let key = "";
  let timer: number | undefined;
  let abort: AbortController | null = null;
  let inf: StrobeInfo = { state: "idle", message: null, reference_label: null, query: null, rows: [], fetches: 0 };
  const lastZoom = (): [number, number] | null => zoom;

  const showMessage = (text: string, state: StrobeInfo["state"] = "message") => {
    inf = { ...inf, state, message: text, rows: state === "loading" ? inf.rows : [] };
    message.hidden = false;
    message.textContent = text;
    if (state !== "loading") { disks.replaceChildren(); table.replaceChildren(); }
  };

  const renderControls = () => {
    const s = ctx.settings();
    refsSel.value = s.strobe_refs;
    const opts: [string, string, boolean][] = [
      ["auto", `auto (${log?.has_truth ? "truth" : "magnetometer"})`, true],
      ["truth", "truth", !!log?.has_truth],
      ["mag", "magnetometer", true],
      ...variants.map((v): [string, string, boolean] => [`v:${v.name}`, `variant ${v.name}`, true]),
    ];
    if (!opts.some(([v]) => v === s.strobe_ref)) opts.push([s.strobe_ref, `${s.strobe_ref.replace(/^v:/, "variant ")} (not in this view)`, false]);
    refSel.replaceChildren(...opts.map(([value, label, ok]) => h("option", { value, disabled: !ok || undefined, selected: value === s.strobe_ref || undefined }, label)));
    follow.checked = s.strobe_win === null;
    const win = s.strobe_win ?? zoom;
    if (document.activeElement !== t0In) t0In.value = win ? String(Number(win[0].toFixed(3))) : "";
    if (document.activeElement !== t1In) t1In.value = win ? String(Number(win[1].toFixed(3))) : "";
  };

  /** The server names a variant reference by its run id: show the variant's name. */
  const referenceName = (label: string) => label.replace(/^variant (\S+)/, (m, id: string) => {
    const v = variants.find((x) => x.runId === id);
    return v ? `variant ${v.name}` : m;
  });

  const render = (resp: StrobeResponse, q: StrobeQuery, note: string | null) => {
    message.hidden = note === null;
    message.textContent = note ?? "";
    refLabel.textContent = `measured with ${referenceName(resp.reference_label)} · ${q.t0 !== null ? `${fmtNum(q.t0)}–${fmtNum(q.t1)} s` : "whole log"}`;
    const rows: StrobeRowInfo[] = [];
    const diskEls: HTMLElement[] = [];
    const refCanvas = h("canvas", { testid: "strobe-disk", "data-variant": "reference" });
    drawStrobeDisk(refCanvas, { title: "reference", color: "#888888", refsDeg: resp.refs_deg, flashesDeg: resp.refs_deg, meanLagDeg: null, caption: referenceName(resp.reference_label).replace(/ \(.*\)$/, "") }, DISK_PX);
    diskEls.push(refCanvas);
    const body: HTMLElement[] = [];
    for (const v of variants) {
      const r = v.runId ? resp.runs[v.runId] : undefined;
      if (!r) continue;
      rows.push({ name: v.name, mean_lag_deg: r.mean_lag_deg, mean_lag_ms: r.mean_lag_ms, spread_deg: r.spread_deg, n_flashes: r.n_flashes });
      const cv = h("canvas", { testid: "strobe-disk", "data-variant": v.name });
      drawStrobeDisk(cv, {
        title: v.name, color: v.color, refsDeg: resp.refs_deg, flashesDeg: r.flashes.map((f) => f.angle_deg), meanLagDeg: r.mean_lag_deg,
        caption: r.n_flashes ? `lag ${noMinusZero(fmtNum(r.mean_lag_deg, 1))}° · ${noMinusZero(fmtNum(r.mean_lag_ms, 0))} ms` : "no flash",
      }, DISK_PX);
      diskEls.push(cv);
      const cell = (k: keyof StrobeRowInfo, x: number | null, d: number) => h("td", { class: "num", "data-metric": k }, x === null ? "—" : noMinusZero(fmtNum(x, d)));
      body.push(h("tr", { testid: "strobe-row", "data-variant": v.name },
        h("td", {}, h("span", { class: "swatch", style: `background:${v.color}` }), v.name),
        cell("mean_lag_deg", r.mean_lag_deg, 1), cell("mean_lag_ms", r.mean_lag_ms, 0), cell("spread_deg", r.spread_deg, 1),
        h("td", { class: "num", "data-metric": "n_flashes" }, String(r.n_flashes))));
    }
    disks.replaceChildren(...diskEls);
    table.replaceChildren(
      h("thead", {}, h("tr", {}, h("th", {}, "variant"), h("th", {}, "mean lag °"), h("th", {}, "lag ms"), h("th", {}, "spread °"), h("th", {}, "flashes"))),
      h("tbody", {}, ...body));
    inf = { ...inf, state: "ok", message: note, reference_label: referenceName(resp.reference_label), query: q, rows };
  };

  const fetchNow = async (q: StrobeQuery, note: string | null) => {
    abort?.abort();
    const ctrl = new AbortController();
    abort = ctrl;
    inf = { ...inf, state: "loading", query: q, fetches: inf.fetches + 1 };
    try {
      const resp = await ctx.api.strobe(q, ctrl.signal);
      if (ctrl.signal.aborted) return;
      render(resp, q, note);
    } catch (err) {
      if ((err as Error).name === "AbortError") return;
      refLabel.textContent = "";
      showMessage(err instanceof ApiError ? err.detail : `Could not strobe: ${(err as Error).message}`);
    }
  };

  return {
    el,
    update(l, vs, z) {
      log = l;
      variants = vs;
      zoom = z;
      renderControls();
      const { query, why, note } = strobeQuery(ctx.settings(), l, vs, z);
      const next = JSON.stringify([query, why, note]);
      if (next === key) return;
      key = next;
      window.clearTimeout(timer);
      if (!query) { abort?.abort(); refLabel.textContent = ""; showMessage(why ?? "", "idle"); return; }
      // Panning changes the window many times a second: ask once it settles.
      timer = window.setTimeout(() => void fetchNow(query, note), 150);
    },
    info: () => ({ ...inf, rows: inf.rows.map((r) => ({ ...r })) }),
    destroy() {
      window.clearTimeout(timer);
      abort?.abort();
      el.remove();
    },
  };
}
