/** PNG export: the visible panels' canvases composited into one image with titles. */
export interface ExportItem {
  title: string;
  canvas: HTMLCanvasElement;
}

export function compositePng(items: ExportItem[], legend: { label: string; color: string }[], background: string, foreground: string): HTMLCanvasElement {
  const dpr = Math.max(1, window.devicePixelRatio || 1);
  const titleH = 18 * dpr;
  const gap = 8 * dpr;
  const legendH = legend.length ? 22 * dpr : 0;
  const width = Math.max(400 * dpr, ...items.map((i) => i.canvas.width)) + 2 * gap;
  const height = legendH + items.reduce((h, i) => h + titleH + i.canvas.height + gap, gap);
  const out = document.createElement("canvas");
  out.width = width;
  out.height = height;
  const ctx = out.getContext("2d");
  if (!ctx) return out;
  ctx.fillStyle = background;
  ctx.fillRect(0, 0, width, height);
  ctx.font = `${12 * dpr}px system-ui, sans-serif`;
  let x = gap;
  for (const l of legend) {
    ctx.fillStyle = l.color;
    ctx.fillRect(x, gap, 14 * dpr, 10 * dpr);
    ctx.fillStyle = foreground;
    ctx.fillText(l.label, x + 18 * dpr, gap + 10 * dpr);
    x += ctx.measureText(l.label).width + 36 * dpr;
  }
  let y = legendH + gap;
  for (const item of items) {
    ctx.fillStyle = foreground;
    ctx.fillText(item.title, gap, y + 13 * dpr);
    y += titleH;
    ctx.drawImage(item.canvas, gap, y);
    y += item.canvas.height + gap;
  }
  return out;
}

export function downloadCanvas(canvas: HTMLCanvasElement, filename: string): void {
  canvas.toBlob((blob) => {
    if (!blob) return;
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = filename;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 5000);
  }, "image/png");
}
