/**
 * One strobe disk: the note's long-exposure photograph (figs 13–14) drawn on a canvas. The
 * platter seen from above, north up, headings clockwise; hollow rings where a flash lands
 * with no lag (the reference headings), and a dot wherever the LED flashed, at the
 * reference heading of that instant. A lagging estimate flashes past its ring in the
 * direction of the spin; a line marks the mean lag.
 */
export interface StrobeDiskSpec {
  title: string;
  color: string;
  /** The reference headings, deg (the rings). */
  refsDeg: number[];
  /** Flash angles, deg clockwise from north. */
  flashesDeg: number[];
  /** Mean lag, deg (a line at ref + lag for each ref), or null. */
  meanLagDeg: number | null;
  /** One line under the title ("lag 39.8° · 85 ms"). */
  caption: string;
}

function cssVar(name: string, fallback: string): string {
  const v = getComputedStyle(document.documentElement).getPropertyValue(name).trim();
  return v || fallback;
}

/** Canvas position of heading `deg` (clockwise from north = up) at radius `r` around (cx, cy). */
export function diskXY(deg: number, r: number, cx: number, cy: number): [number, number] {
  const a = (deg * Math.PI) / 180;
  return [cx + r * Math.sin(a), cy - r * Math.cos(a)];
}

export function drawStrobeDisk(canvas: HTMLCanvasElement, spec: StrobeDiskSpec, sizePx: number): void {
  const dpr = window.devicePixelRatio || 1;
  const head = 34;
  canvas.width = Math.round(sizePx * dpr);
  canvas.height = Math.round((sizePx + head) * dpr);
  canvas.style.width = `${sizePx}px`;
  canvas.style.height = `${sizePx + head}px`;
  const ctx = canvas.getContext("2d");
  if (!ctx) return;
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  const fg = cssVar("--fg", "#1b1f24");
  const muted = cssVar("--fg-muted", "#5d6670");
  const plate = cssVar("--bg-2", "#f4f5f7");
  const border = cssVar("--border", "#d8dce1");
  ctx.clearRect(0, 0, sizePx, sizePx + head);

  ctx.fillStyle = fg;
  ctx.font = "600 12px system-ui, sans-serif";
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  ctx.fillText(spec.title, sizePx / 2, 2, sizePx - 4);
  ctx.fillStyle = muted;
  ctx.font = "11px system-ui, sans-serif";
  ctx.fillText(spec.caption, sizePx / 2, 17, sizePx - 4);

  const cx = sizePx / 2;
  const cy = head + sizePx / 2;
  const R = sizePx / 2 - 14;
  ctx.beginPath();
  ctx.arc(cx, cy, R, 0, 2 * Math.PI);
  ctx.fillStyle = plate;
  ctx.fill();
  ctx.strokeStyle = border;
  ctx.lineWidth = 1;
  ctx.stroke();
  ctx.fillStyle = muted;
  ctx.font = "10px system-ui, sans-serif";
  ctx.textBaseline = "middle";
  for (const [deg, name] of [[0, "N"], [90, "E"], [180, "S"], [270, "W"]] as const) {
    const [x, y] = diskXY(deg, R + 8, cx, cy);
    ctx.fillText(name, x, y);
  }

  const rLed = R * 0.78;
  // The reference pattern: where each flash lands when the estimate does not lag.
  ctx.strokeStyle = muted;
  ctx.lineWidth = 1.5;
  for (const ref of spec.refsDeg) {
    const [x, y] = diskXY(ref, rLed, cx, cy);
    ctx.beginPath();
    ctx.arc(x, y, 6, 0, 2 * Math.PI);
    ctx.stroke();
  }
  if (spec.meanLagDeg !== null) {
    ctx.strokeStyle = spec.color;
    ctx.globalAlpha = 0.6;
    ctx.lineWidth = 1;
    for (const ref of spec.refsDeg) {
      const [x, y] = diskXY(ref + spec.meanLagDeg, rLed + 10, cx, cy);
      ctx.beginPath();
      ctx.moveTo(cx, cy);
      ctx.lineTo(x, y);
      ctx.stroke();
    }
    ctx.globalAlpha = 1;
  }
  // The exposure: every flash, translucent, so repeated flashes build up a bright spot.
  ctx.fillStyle = spec.color;
  ctx.globalAlpha = Math.max(0.15, Math.min(0.7, 6 / Math.max(1, spec.flashesDeg.length / Math.max(1, spec.refsDeg.length))));
  for (const a of spec.flashesDeg) {
    const [x, y] = diskXY(a, rLed, cx, cy);
    ctx.beginPath();
    ctx.arc(x, y, 4, 0, 2 * Math.PI);
    ctx.fill();
  }
  ctx.globalAlpha = 1;
  ctx.beginPath();
  ctx.arc(cx, cy, 2.5, 0, 2 * Math.PI);
  ctx.fillStyle = muted;
  ctx.fill();
}
