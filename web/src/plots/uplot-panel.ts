/**
 * The one plot factory: a catalogue `PanelSpec` plus aligned data -> a uPlot in a card.
 * All panels share one `cursor.sync` key (hover), and report x-scale changes (drag-zoom,
 * wheel zoom, shift-drag pan, double-click reset) through `onWindow`, which the comparison
 * view applies to every panel, so they zoom and pan together.
 */
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import type { PanelSpec } from "./catalog";

export interface PanelLine {
  /** Full label ("boosted r6"), used by the test hook and PNG legend. */
  label: string;
  /** Readout group (the variant's name; "" for log series) and the component's short name. */
  group?: string;
  short?: string;
  color: string;
  dash?: number[];
  values: (number | null)[];
}

export interface PanelData {
  t: number[];
  lines: PanelLine[];
}

export interface PanelInfo {
  id: string;
  title: string;
  absent: string | null;
  labels: string[];
  seriesLengths: number[];
  firstValues: (number | null)[];
  xRange: [number, number] | null;
  nPoints: number;
}

export interface PanelOptions {
  syncKey: string;
  width: number;
  height: number;
  /** The user changed the x window on this panel. */
  onWindow: (t0: number, t1: number) => void;
  /** The cursor moved to time t (null: left the plot). */
  onCursor: (t: number | null) => void;
  /** The whole log's time range (double-click resets to it). */
  fullRange: () => [number, number];
  /** y scale multiplier label (e.g. "×16384"). */
  yNote?: string;
}

export interface PanelHandle {
  readonly spec: PanelSpec;
  readonly el: HTMLElement;
  setData(data: PanelData | null, absent?: string | null): void;
  setWindow(t0: number, t1: number): void;
  setCursor(t: number | null): void;
  setYNote(note: string | undefined): void;
  resize(width: number): void;
  info(): PanelInfo;
  /** The plot canvas (for PNG export); null when the panel shows a reason. */
  canvas(): HTMLCanvasElement | null;
  destroy(): void;
}

/** >0 while panels are moved programmatically (sync fan-out included): do not report. */
let programmaticCursor = 0;

const DASHES: number[][] = [[], [7, 4], [2, 3]];
export function dashFor(component: number): number[] {
  return DASHES[component % DASHES.length];
}

function cssVar(name: string, fallback: string): string {
  const v = getComputedStyle(document.documentElement).getPropertyValue(name).trim();
  return v || fallback;
}

function fmtVal(v: number | null | undefined): string {
  if (v === null || v === undefined || !Number.isFinite(v)) return "–";
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(3);
  return v.toPrecision(4);
}

export function createPanel(spec: PanelSpec, opts: PanelOptions): PanelHandle {
  const el = document.createElement("section");
  el.className = "panel";
  el.dataset.testid = `panel-${spec.id}`;
  el.dataset.panel = spec.id;
  const head = document.createElement("header");
  head.className = "panel-head";
  const title = document.createElement("h3");
  const note = document.createElement("span");
  note.className = "panel-note";
  head.append(title, note);
  const readout = document.createElement("div");
  readout.className = "readout";
  readout.dataset.testid = `readout-${spec.id}`;
  const body = document.createElement("div");
  body.className = "panel-body";
  el.append(head, readout, body);

  let yNote = opts.yNote;
  let dashKey = "";
  const renderTitle = () => {
    title.textContent = spec.title;
    note.textContent = [spec.unit, yNote, dashKey].filter(Boolean).join("  ");
  };
  renderTitle();

  let plot: uPlot | null = null;
  let signature = "";
  let data: PanelData | null = null;
  let absent: string | null = null;
  let width = opts.width;
  let applying = false;
  let win: [number, number] | null = null;

  const build = (d: PanelData) => {
    plot?.destroy();
    body.replaceChildren();
    const axisStroke = cssVar("--fg-muted", "#666");
    const grid = cssVar("--grid", "rgba(128,128,128,0.2)");
    const series: uPlot.Series[] = [
      { label: "t (s)", value: (_u, v) => (v == null ? "–" : v.toFixed(3)) },
      ...d.lines.map((l) => ({
        label: l.label, stroke: l.color, dash: l.dash, width: 1.25, spanGaps: false, points: { show: false },
        value: (_u: uPlot, v: number | null) => fmtVal(v),
      })),
    ];
    const options: uPlot.Options = {
      width, height: opts.height,
      pxAlign: false,
      series,
      legend: { show: false },
      scales: {
        x: { time: false, auto: false },
        y: spec.yRange ? { range: () => scaledRange(spec.yRange!, yNote) } : { auto: true },
      },
      axes: [
        { stroke: axisStroke, grid: { stroke: grid, width: 1 }, ticks: { stroke: grid }, size: 28 },
        { stroke: axisStroke, grid: { stroke: grid, width: 1 }, ticks: { stroke: grid }, size: 60 },
      ],
      cursor: {
        y: false,
        sync: { key: opts.syncKey, setSeries: false },
        drag: { x: true, y: false, setScale: true },
        points: { show: false },
      },
      hooks: {
        setScale: [(u, key) => {
          if (key !== "x" || applying) return;
          const min = u.scales.x.min;
          const max = u.scales.x.max;
          if (min != null && max != null && max > min) {
            win = [min, max];
            opts.onWindow(min, max);
          }
        }],
        setCursor: [(u) => {
          renderReadout(u.cursor.idx ?? null);
          if (programmaticCursor > 0) return;
          const left = u.cursor.left;
          if (left == null || left < 0) { opts.onCursor(null); return; }
          opts.onCursor(u.posToVal(left, "x"));
        }],
      },
    };
    const aligned = [d.t, ...d.lines.map((l) => l.values)] as uPlot.AlignedData;
    applying = true; // construction sets the scale to the data's range: not a user action
    try {
      plot = new uPlot(options, aligned, body);
      if (win) plot.setScale("x", { min: win[0], max: win[1] });
    } finally {
      applying = false;
    }
    bindGestures(plot);
  };

  /** One compact line: per variant, its swatch, name and the value of each component at the cursor. */
  const renderReadout = (idx: number | null) => {
    if (!data) { readout.replaceChildren(); return; }
    const t = idx !== null ? data.t[idx] : null;
    const groups = new Map<string, PanelLine[]>();
    for (const l of data.lines) {
      const g = l.group ?? l.label;
      if (!groups.has(g)) groups.set(g, []);
      groups.get(g)!.push(l);
    }
    const parts: HTMLElement[] = [];
    const tEl = document.createElement("span");
    tEl.className = "ro-t";
    tEl.textContent = t !== null && t !== undefined ? `t ${t.toFixed(3)} s` : "t –";
    parts.push(tEl);
    for (const [g, lines] of groups) {
      const span = document.createElement("span");
      span.className = "ro-group";
      const sw = document.createElement("i");
      sw.style.background = lines[0].color;
      span.append(sw, `${g ? `${g} ` : ""}`);
      for (const l of lines) {
        const v = idx !== null ? l.values[idx] : null;
        const b = document.createElement("b");
        b.textContent = `${l.short ?? (g ? "" : l.label)}${l.short || !g ? " " : ""}${fmtVal(v)}`;
        span.append(b);
      }
      parts.push(span);
    }
    readout.replaceChildren(...parts);
  };

  const bindGestures = (u: uPlot) => {
    const over = u.over;
    over.addEventListener("wheel", (e) => {
      if (!win) return;
      // A plain vertical wheel scrolls the page (the panels are stacked); Ctrl/⌘/Alt + wheel
      // zooms about the pointer; a horizontal wheel (trackpad swipe) pans.
      if (!(e.ctrlKey || e.metaKey || e.altKey)) {
        if (Math.abs(e.deltaX) > Math.abs(e.deltaY) && e.deltaX !== 0) {
          e.preventDefault();
          const [a, b] = win;
          const dt = (e.deltaX / over.getBoundingClientRect().width) * (b - a);
          opts.onWindow(a + dt, b + dt);
        }
        return;
      }
      e.preventDefault();
      const rect = over.getBoundingClientRect();
      const frac = Math.min(1, Math.max(0, (e.clientX - rect.left) / rect.width));
      const factor = e.deltaY < 0 ? 0.8 : 1.25;
      const [a, b] = win;
      const at = a + frac * (b - a);
      opts.onWindow(at - (at - a) * factor, at + (b - at) * factor);
    }, { passive: false });
    over.addEventListener("mousedown", (e) => {
      if (!(e.shiftKey || e.button === 1) || !win) return;
      e.stopImmediatePropagation();
      e.preventDefault();
      const startX = e.clientX;
      const [a, b] = win;
      const perPx = (b - a) / over.getBoundingClientRect().width;
      const move = (ev: MouseEvent) => {
        const dt = -(ev.clientX - startX) * perPx;
        opts.onWindow(a + dt, b + dt);
      };
      const up = () => { window.removeEventListener("mousemove", move); window.removeEventListener("mouseup", up); };
      window.addEventListener("mousemove", move);
      window.addEventListener("mouseup", up);
    }, { capture: true });
    over.addEventListener("dblclick", (e) => {
      e.stopImmediatePropagation();
      const [a, b] = opts.fullRange();
      opts.onWindow(a, b);
    }, { capture: true });
  };

  const showAbsent = (reason: string) => {
    plot?.destroy();
    plot = null;
    signature = "";
    const p = document.createElement("p");
    p.className = "panel-absent";
    p.dataset.testid = `absent-${spec.id}`;
    p.textContent = reason;
    body.replaceChildren(p);
  };

  const handle: PanelHandle = {
    spec, el,
    setData(d, reason = null) {
      absent = reason;
      data = d;
      if (reason || !d) {
        showAbsent(reason ?? "no data");
        return;
      }
      renderReadout(null);
      // Several variants x several components: colour = variant, dash = component.
      const dashed = d.lines.filter((l) => l.group && l.short && l.dash);
      const names = [...new Set(dashed.map((l) => l.short!))];
      const marks = ["solid", "dashed", "dotted"];
      const nextKey = names.length > 1 ? names.map((n, i) => `${n} ${marks[i % 3]}`).join(" · ") : "";
      if (nextKey !== dashKey) { dashKey = nextKey; renderTitle(); }
      const sig = d.lines.map((l) => `${l.label}|${l.color}|${(l.dash ?? []).join(".")}`).join(";") + `|${yNote ?? ""}`;
      if (!plot || sig !== signature) {
        signature = sig;
        build(d);
      } else {
        applying = true;
        plot.setData([d.t, ...d.lines.map((l) => l.values)] as uPlot.AlignedData, false);
        if (win) plot.setScale("x", { min: win[0], max: win[1] });
        applying = false;
      }
    },
    setWindow(t0, t1) {
      win = [t0, t1];
      if (!plot) return;
      applying = true;
      plot.setScale("x", { min: t0, max: t1 });
      applying = false;
    },
    setCursor(t) {
      // After uPlot's pending redraw (a setData/setScale in the same tick would reset it).
      cancelAnimationFrame(cursorFrame);
      cursorFrame = requestAnimationFrame(() => applyCursor(t));
    },
    setYNote(n) {
      yNote = n;
      renderTitle();
    },
    resize(w) {
      width = w;
      plot?.setSize({ width: w, height: opts.height });
    },
    info() {
      return panelInfo();
    },
    canvas: () => (plot ? plot.ctx.canvas : null),
    destroy() {
      cancelAnimationFrame(cursorFrame);
      plot?.destroy();
      plot = null;
      el.remove();
    },
  };

  let cursorFrame = 0;
  function applyCursor(t: number | null): void {
    if (!plot) return;
    programmaticCursor++;
    try {
      if (t === null) plot.setCursor({ left: -10, top: -10 });
      else {
        const left = plot.valToPos(t, "x");
        if (Number.isFinite(left)) plot.setCursor({ left, top: plot.bbox.height / devicePixelRatio / 2 });
      }
    } finally {
      programmaticCursor--;
    }
  }

  function panelInfo(): PanelInfo {
    const lines = data?.lines ?? [];
    return {
      id: spec.id, title: spec.title, absent,
      labels: lines.map((l) => l.label),
      seriesLengths: lines.map((l) => l.values.reduce<number>((n, v) => (v !== null && Number.isFinite(v) ? n + 1 : n), 0)),
      firstValues: lines.map((l) => l.values.find((v) => v !== null && Number.isFinite(v)) ?? null),
      xRange: plot && plot.scales.x.min != null && plot.scales.x.max != null ? [plot.scales.x.min, plot.scales.x.max] : null,
      nPoints: data?.t.length ?? 0,
    };
  }

  return handle;
}

function scaledRange(range: [number, number], yNote: string | undefined): [number, number] {
  const m = yNote?.startsWith("×") ? Number(yNote.slice(1)) : 1;
  return [range[0] * m, range[1] * m];
}
