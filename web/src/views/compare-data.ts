/**
 * Data for the comparison view: runs per variant (POST /api/runs, cached by preset +
 * overrides) and windowed series (min/max per bucket from the server), fetched with a margin
 * around the visible window so panning shows data at once, refetched when the window leaves
 * the fetched range or needs finer detail than it holds.
 */
import type { Api } from "../api/client";
import type { LogInfo, RunInfo, RunMetrics, SeriesResponse } from "../api/types";
import type { VariantState } from "../state/permalink";

export function variantKey(v: Pick<VariantState, "preset" | "overrides">): string {
  const o = Object.keys(v.overrides).sort().map((k) => [k, v.overrides[k]]);
  return JSON.stringify([v.preset, o]);
}

export interface RunEntry {
  key: string;
  promise: Promise<RunInfo>;
  info?: RunInfo;
  error?: { message: string; field: string | null };
  metrics?: RunMetrics | null;
}

export interface FetchRecord {
  t0: number;
  t1: number;
  maxPoints: number;
  /** Points per series in the log response and in each run response. */
  nPoints: number;
  nTotal: number;
  decimated: boolean;
  ms: number;
  at: number;
}

export interface WindowData {
  t0: number;
  t1: number;
  maxPoints: number;
  log: SeriesResponse | null;
  runs: Map<string, SeriesResponse>;
}

/** The window to fetch for a visible window: a margin of half a window on each side. */
export function fetchWindow(t0: number, t1: number, full: [number, number], margin = 0.5): [number, number] {
  const span = t1 - t0;
  return [Math.max(full[0], t0 - margin * span), Math.min(full[1], t1 + margin * span)];
}

/** Whether fetched data still serves a visible window at a given pixel width. */
export function covers(have: { t0: number; t1: number; maxPoints: number; nTotal?: number } | null, t0: number, t1: number, widthPx: number, full: [number, number]): boolean {
  if (!have) return false;
  const eps = 1e-9 * Math.max(1, Math.abs(full[1]));
  if (t0 < have.t0 - eps && t0 > full[0] + eps) return false;
  if (t1 > have.t1 + eps && t1 < full[1] - eps) return false;
  // Buckets per pixel in the visible part must stay >= ~0.5 (or the data is already raw).
  const density = (have.maxPoints * ((t1 - t0) / (have.t1 - have.t0))) / widthPx;
  return density >= 0.5 || have.nTotal !== undefined && have.nTotal <= have.maxPoints;
}

export class CompareData {
  private runs = new Map<string, RunEntry>();
  private abort: AbortController | null = null;
  readonly fetches: FetchRecord[] = [];
  current: WindowData | null = null;

  constructor(private readonly api: Api, readonly log: LogInfo) {}

  run(v: VariantState): RunEntry {
    const key = variantKey(v);
    let entry = this.runs.get(key);
    if (!entry) {
      const e: RunEntry = {
        key,
        promise: this.api.createRun({ log_id: this.log.id, variant: { preset: v.preset, overrides: v.overrides }, init: "sensors" }),
      };
      e.promise.then((info) => { e.info = info; }, (err: { message?: string; field?: string | null }) => {
        e.error = { message: err.message ?? String(err), field: err.field ?? null };
      });
      entry = e;
      this.runs.set(key, e);
    }
    return entry;
  }

  async metrics(entry: RunEntry): Promise<RunMetrics | null> {
    if (entry.metrics !== undefined) return entry.metrics;
    const info = await entry.promise;
    try {
      entry.metrics = await this.api.runMetrics(info.run_id);
    } catch {
      entry.metrics = null;
    }
    return entry.metrics;
  }

  /** Fetch series for [t0, t1] (already including any margin) for the log and the given runs. */
  async fetch(t0: number, t1: number, maxPoints: number, logNames: string[], runIds: string[], runNames: string[] | ((runId: string) => string[])): Promise<WindowData | null> {
    const namesOf = typeof runNames === "function" ? runNames : () => runNames;
    this.abort?.abort();
    const ctrl = new AbortController();
    this.abort = ctrl;
    const started = performance.now();
    const q = { t0, t1, maxPoints };
    try {
      const [log, ...runResps] = await Promise.all([
        logNames.length ? this.api.logSeries(this.log.id, { ...q, names: logNames }, ctrl.signal) : Promise.resolve(null),
        ...runIds.map((id) => this.api.runSeries(id, { ...q, names: namesOf(id) }, ctrl.signal)),
      ]);
      if (ctrl.signal.aborted) return null;
      const runs = new Map<string, SeriesResponse>();
      runIds.forEach((id, i) => runs.set(id, runResps[i]));
      const any = log ?? runResps[0];
      this.fetches.push({
        t0, t1, maxPoints, nPoints: any ? any.t.length : 0, nTotal: any ? any.n_total : 0,
        decimated: any ? any.decimated : false, ms: performance.now() - started, at: Date.now(),
      });
      if (this.fetches.length > 50) this.fetches.shift();
      this.current = { t0, t1, maxPoints, log, runs };
      return this.current;
    } catch (err) {
      if ((err as Error).name === "AbortError") return null;
      throw err;
    } finally {
      if (this.abort === ctrl) this.abort = null;
    }
  }

  dispose(): void {
    this.abort?.abort();
  }
}
