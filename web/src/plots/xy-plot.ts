/**
 * XY roll-pitch trajectory (the note's figures 5–6): rmat[6] against rmat[7] per variant,
 * over the current time window, with a marker at the cursor. A plain canvas: uPlot is
 * built for a shared x axis, and this plot has none.
 */
export interface XyTrace {
  label: string;
  color: string;
  t: number[];
  x: (number | null)[];
  y: (number | null)[];
}

export interface XyHandle {
  readonly el: HTMLElement;
  setTraces(traces: XyTrace[], window: [number, number] | null, scale: number): void;
  setCursor(t: number | null): void;
  canvas(): HTMLCanvasElement;
  info(): { points: number[] };
  destroy(): void;
}

function cssVar(name: string, fallback: string): string {
  const v = getComputedStyle(document.documentElement).getPropertyValue(name).trim();
  return v || fallback;
}

export function createXyPlot(size: number): XyHandle {
  const el = document.createElement("section");
  el.className = "panel xy-panel";
  el.dataset.testid = "panel-xy";
  const head = document.createElement("header");
  head.className = "panel-head";
  head.innerHTML = `<h3>Roll-pitch trajectory r6 vs r7 (current window)</h3>`;
  const cv = document.createElement("canvas");
  cv.dataset.testid = "xy-canvas";
  el.append(head, cv);

  let traces: XyTrace[] = [];
  let win: [number, number] | null = null;
  let cursor: number | null = null;
  let scale = 1;
  const dpr = Math.max(1, window.devicePixelRatio || 1);
  cv.width = size * dpr;
  cv.height = size * dpr;
  cv.style.width = `${size}px`;
  cv.style.height = `${size}px`;

  const draw = () => {
    const ctx = cv.getContext("2d");
    if (!ctx) return;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, size, size);
    const pad = 28;
    const inWin = (t: number) => !win || (t >= win[0] && t <= win[1]);
    let lim = 0;
    for (const tr of traces) {
      for (let i = 0; i < tr.t.length; i++) {
        if (!inWin(tr.t[i])) continue;
        const x = tr.x[i];
        const y = tr.y[i];
        if (x !== null && Number.isFinite(x)) lim = Math.max(lim, Math.abs(x));
        if (y !== null && Number.isFinite(y)) lim = Math.max(lim, Math.abs(y));
      }
    }
    lim = lim > 0 ? lim * 1.1 : 0.1 * scale;
    const px = (v: number) => pad + ((v + lim) / (2 * lim)) * (size - 2 * pad);
    const py = (v: number) => size - pad - ((v + lim) / (2 * lim)) * (size - 2 * pad);
    ctx.strokeStyle = cssVar("--grid", "rgba(128,128,128,0.3)");
    ctx.fillStyle = cssVar("--fg-muted", "#666");
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(px(0), pad); ctx.lineTo(px(0), size - pad);
    ctx.moveTo(pad, py(0)); ctx.lineTo(size - pad, py(0));
    ctx.strokeRect(pad, pad, size - 2 * pad, size - 2 * pad);
    ctx.stroke();
    ctx.font = "11px system-ui, sans-serif";
    ctx.fillText(`r6 ±${lim.toPrecision(2)}`, size - pad - 70, size - 8);
    ctx.fillText("r7", 6, pad - 8);
    for (const tr of traces) {
      ctx.strokeStyle = tr.color;
      ctx.lineWidth = 1;
      ctx.beginPath();
      let pen = false;
      for (let i = 0; i < tr.t.length; i++) {
        const x = tr.x[i];
        const y = tr.y[i];
        if (!inWin(tr.t[i]) || x === null || y === null || !Number.isFinite(x) || !Number.isFinite(y)) { pen = false; continue; }
        if (pen) ctx.lineTo(px(x), py(y)); else ctx.moveTo(px(x), py(y));
        pen = true;
      }
      ctx.stroke();
      if (cursor !== null) {
        const i = nearest(tr.t, cursor);
        const x = tr.x[i];
        const y = tr.y[i];
        if (i >= 0 && x !== null && y !== null) {
          ctx.fillStyle = tr.color;
          ctx.beginPath();
          ctx.arc(px(x), py(y), 4, 0, 2 * Math.PI);
          ctx.fill();
        }
      }
    }
  };

  return {
    el,
    setTraces(next, w, s) { traces = next; win = w; scale = s; draw(); },
    setCursor(t) { cursor = t; draw(); },
    canvas: () => cv,
    info: () => ({ points: traces.map((tr) => tr.t.filter((t) => !win || (t >= win[0] && t <= win[1])).length) }),
    destroy() { el.remove(); },
  };
}

/** Index of the sample nearest to t in a sorted array (-1 if empty). */
export function nearest(ts: number[], t: number): number {
  if (!ts.length) return -1;
  let lo = 0;
  let hi = ts.length - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (ts[mid] < t) lo = mid; else hi = mid;
  }
  return Math.abs(ts[lo] - t) <= Math.abs(ts[hi] - t) ? lo : hi;
}
