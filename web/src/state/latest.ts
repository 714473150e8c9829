/**
 * "Latest value wins" delivery for a stream of values (the 3D view's time): at most one
 * request in flight and at most one per animation frame; values pushed meanwhile collapse
 * into the newest, which is sent when the previous request settles. A request is never
 * made per sample: a 60 Hz cursor sweep costs one request per frame at most, and fewer
 * when the round trip is longer than a frame.
 */
export interface LatestStats {
  /** Values pushed. */
  pushed: number;
  /** Requests made. */
  sent: number;
  /** Requests that failed. */
  failed: number;
  /** True while a request is in flight. */
  inFlight: boolean;
  /** Round trip of the last settled request, ms. */
  lastMs: number | null;
  /** Recent round trips, ms (the last 50). */
  recentMs: number[];
}

export interface LatestSender<T> {
  push(value: T): void;
  /** Promise that settles once nothing is pending or in flight. */
  idle(): Promise<void>;
  stats(): LatestStats;
  /** Drop anything pending; a request in flight still settles but nothing follows it. */
  cancel(): void;
}

export interface LatestOptions {
  /** Run `fn` before the next paint (default `requestAnimationFrame`). */
  frame?: (fn: () => void) => unknown;
  now?: () => number;
  onError?: (err: unknown) => void;
}

export function latestSender<T>(send: (value: T) => Promise<unknown>, opts: LatestOptions = {}): LatestSender<T> {
  const frame = opts.frame ?? ((fn: () => void) => requestAnimationFrame(() => fn()));
  const now = opts.now ?? (() => performance.now());
  let pending: { value: T } | null = null;
  let inFlight = false;
  let scheduled = false;
  let cancelled = false;
  let waiters: (() => void)[] = [];
  const st: LatestStats = { pushed: 0, sent: 0, failed: 0, inFlight: false, lastMs: null, recentMs: [] };

  const settleWaiters = () => {
    if (pending || inFlight || scheduled) return;
    const w = waiters;
    waiters = [];
    for (const fn of w) fn();
  };

  const schedule = () => {
    if (scheduled || inFlight || !pending || cancelled) return;
    scheduled = true;
    frame(flush);
  };

  const flush = () => {
    scheduled = false;
    if (inFlight || !pending || cancelled) { settleWaiters(); return; }
    const { value } = pending;
    pending = null;
    inFlight = st.inFlight = true;
    st.sent++;
    const started = now();
    let p: Promise<unknown>;
    try {
      p = send(value);
    } catch (err) {
      p = Promise.reject(err);
    }
    p.then(() => undefined, (err: unknown) => { st.failed++; opts.onError?.(err); }).finally(() => {
      inFlight = st.inFlight = false;
      st.lastMs = now() - started;
      st.recentMs.push(st.lastMs);
      if (st.recentMs.length > 50) st.recentMs.shift();
      schedule();
      settleWaiters();
    });
  };

  return {
    push(value) {
      if (cancelled) return;
      st.pushed++;
      pending = { value };
      schedule();
    },
    idle() {
      if (!pending && !inFlight && !scheduled) return Promise.resolve();
      return new Promise((resolve) => waiters.push(resolve));
    },
    stats: () => ({ ...st, recentMs: [...st.recentMs] }),
    cancel() {
      cancelled = true;
      pending = null;
      settleWaiters();
    },
  };
}
