/**
 * Thin typed client of the Dizzy API: `fetch` plus JSON, every non-2xx turned into an
 * `ApiError` carrying the server's `{detail, line, column, field}`.
 */
import type {
  Camera, ColumnMapping, ErrorBody, Health, LogCreated, LogInfo, RunCreate, RunInfo, RunMetrics,
  SceneClient, SceneCreate, SceneInfo, SceneTimeSet, SeriesResponse, StrobeResponse, VariantsInfo,
  ViewCreated, ViewRecord,
} from "./types";

export class ApiError extends Error {
  readonly status: number;
  readonly detail: string;
  readonly line: number | null;
  readonly column: string | number | null;
  readonly field: string | null;

  constructor(status: number, body: Partial<ErrorBody>) {
    const detail = detailText(body.detail) ?? `HTTP ${status}`;
    super(detail);
    this.name = "ApiError";
    this.status = status;
    this.detail = detail;
    this.line = typeof body.line === "number" ? body.line : null;
    this.column = typeof body.column === "string" || typeof body.column === "number" ? body.column : null;
    this.field = typeof body.field === "string" ? body.field : null;
  }

  /** True when no importer recognised the file (offer the column mapping form). */
  get unknownFormat(): boolean {
    return this.field === "format" || /unrecogni[sz]ed (log )?format|unknown (log )?format|cannot detect|could not detect/i.test(this.detail);
  }

  /** "line 12, column gx: reason" style text for people. */
  describe(): string {
    const where: string[] = [];
    if (this.line !== null && !this.detail.includes(`line ${this.line}`)) where.push(`line ${this.line}`);
    if (this.column !== null && !this.detail.includes(`column ${this.column}`)) where.push(`column ${this.column}`);
    return where.length ? `${this.detail} (${where.join(", ")})` : this.detail;
  }
}

/** FastAPI's own 422 bodies carry `detail: [{loc, msg}]`; flatten them to one line. */
function detailText(detail: unknown): string | undefined {
  if (typeof detail === "string") return detail;
  if (Array.isArray(detail)) {
    return detail
      .map((d) => {
        const item = d as { loc?: unknown[]; msg?: string };
        const loc = Array.isArray(item.loc) ? item.loc.filter((x) => x !== "body").join(".") : "";
        return loc ? `${loc}: ${item.msg ?? ""}` : String(item.msg ?? "");
      })
      .join("; ");
  }
  return undefined;
}

function fieldOf(detail: unknown): string | null {
  if (Array.isArray(detail) && detail.length) {
    const loc = (detail[0] as { loc?: unknown[] }).loc;
    if (Array.isArray(loc) && loc.length) return String(loc[loc.length - 1]);
  }
  return null;
}

export async function errorFromBody(status: number, text: string): Promise<ApiError> {
  let body: Partial<ErrorBody> = {};
  try {
    const parsed: unknown = JSON.parse(text);
    if (parsed && typeof parsed === "object") {
      body = parsed as Partial<ErrorBody>;
      if (body.field == null) body.field = fieldOf(body.detail);
    }
  } catch {
    body = { detail: text.trim().slice(0, 300) || `HTTP ${status}` };
  }
  if (status === 413 && !body.detail) body.detail = "the file is too large for this server";
  return new ApiError(status, body);
}

export type FetchLike = (input: string, init?: RequestInit) => Promise<Response>;

/** Observers of every request (for the busy indicator and the test hook). */
export interface RequestEvent {
  method: string;
  url: string;
  status?: number;
  done: boolean;
  ms?: number;
}

export class Api {
  private readonly base: string;
  private readonly fetchFn: FetchLike;
  private listeners: ((e: RequestEvent) => void)[] = [];

  constructor(base = "", fetchFn?: FetchLike) {
    this.base = base;
    this.fetchFn = fetchFn ?? ((input, init) => fetch(input, init));
  }

  onRequest(fn: (e: RequestEvent) => void): () => void {
    this.listeners.push(fn);
    return () => { this.listeners = this.listeners.filter((f) => f !== fn); };
  }

  private emit(e: RequestEvent): void {
    for (const fn of this.listeners) fn(e);
  }

  async request<T>(method: string, path: string, body?: unknown, opts: { headers?: Record<string, string>; signal?: AbortSignal } = {}): Promise<T> {
    const url = this.base + path;
    const headers: Record<string, string> = { Accept: "application/json", ...opts.headers };
    const init: RequestInit = { method, headers, signal: opts.signal };
    if (body !== undefined) {
      headers["Content-Type"] = "application/json";
      init.body = JSON.stringify(body);
    }
    const started = performance.now();
    this.emit({ method, url, done: false });
    let res: Response;
    try {
      res = await this.fetchFn(url, init);
    } catch (err) {
      this.emit({ method, url, done: true, status: 0, ms: performance.now() - started });
      if (err instanceof DOMException && err.name === "AbortError") throw err;
      throw new ApiError(0, { detail: `cannot reach the server (${(err as Error).message ?? err})` });
    }
    this.emit({ method, url, done: true, status: res.status, ms: performance.now() - started });
    if (!res.ok) throw await errorFromBody(res.status, await res.text());
    if (res.status === 204) return undefined as T;
    const text = await res.text();
    return (text ? JSON.parse(text) : undefined) as T;
  }

  health(): Promise<Health> { return this.request("GET", "/healthz"); }
  variants(): Promise<VariantsInfo> { return this.request("GET", "/api/variants"); }
  listLogs(): Promise<{ logs: LogInfo[] }> { return this.request("GET", "/api/logs"); }
  getLog(id: string): Promise<LogInfo> { return this.request("GET", `/api/logs/${enc(id)}`); }
  deleteLog(id: string, token: string): Promise<void> {
    return this.request("DELETE", `/api/logs/${enc(id)}`, undefined, { headers: { "X-Delete-Token": token } });
  }

  logSeries(id: string, q: SeriesQuery, signal?: AbortSignal): Promise<SeriesResponse> {
    return this.request("GET", `/api/logs/${enc(id)}/series?${seriesQuery(q)}`, undefined, { signal });
  }
  runSeries(runId: string, q: SeriesQuery, signal?: AbortSignal): Promise<SeriesResponse> {
    return this.request("GET", `/api/runs/${enc(runId)}/series?${seriesQuery(q)}`, undefined, { signal });
  }
  createRun(body: RunCreate): Promise<RunInfo> { return this.request("POST", "/api/runs", body); }
  runMetrics(runId: string): Promise<RunMetrics> { return this.request("GET", `/api/runs/${enc(runId)}/metrics`); }
  runCsvUrl(runId: string): string { return `${this.base}/api/runs/${enc(runId)}/export.csv`; }
  createView(state: unknown): Promise<ViewCreated> { return this.request("POST", "/api/views", { state }); }
  getView(slug: string): Promise<ViewRecord> { return this.request("GET", `/api/views/${enc(slug)}`); }

  createScene(body: SceneCreate): Promise<SceneInfo> { return this.request("POST", "/api/scenes", body); }
  getScene(token: string): Promise<SceneInfo> { return this.request("GET", `/api/scenes/${enc(token)}`); }
  deleteScene(token: string): Promise<void> { return this.request("DELETE", `/api/scenes/${enc(token)}`); }
  setSceneTime(token: string, t: number): Promise<SceneTimeSet> { return this.request("PUT", `/api/scenes/${enc(token)}/time`, { t }); }
  sceneCamera(token: string): Promise<Camera> { return this.request("GET", `/api/scenes/${enc(token)}/camera`); }
  sceneClients(token: string): Promise<SceneClient[]> { return this.request("GET", `/api/scenes/${enc(token)}/clients`); }
  /** The viser page of a scene (`SceneInfo.url` is relative to the app's root). */
  sceneUrl(scene: SceneInfo): string { return `${this.base}/${scene.url}`; }
  /** An API path on this server (for requests that must outlive the page: keepalive). */
  url(path: string): string { return this.base + path; }
  strobe(q: StrobeQuery, signal?: AbortSignal): Promise<StrobeResponse> {
    const p = new URLSearchParams({ run_ids: q.runIds.join(","), refs: q.refsDeg.join(","), reference: q.reference });
    if (q.t0 !== null && Number.isFinite(q.t0)) p.set("t0", String(q.t0));
    if (q.t1 !== null && Number.isFinite(q.t1)) p.set("t1", String(q.t1));
    return this.request("GET", `/api/strobe?${p.toString()}`, undefined, { signal });
  }

  /**
   * Upload with transfer progress (XMLHttpRequest: fetch has no upload progress).
   * `onProgress(fraction)` runs during the transfer; `onSent()` once the bytes are out and
   * the server is parsing.
   */
  uploadLog(file: File, opts: UploadOptions = {}): Promise<LogCreated> {
    const form = new FormData();
    form.append("file", file, file.name);
    if (opts.name) form.append("name", opts.name);
    if (opts.public !== undefined) form.append("public", opts.public ? "true" : "false");
    if (opts.mapping) form.append("mapping", JSON.stringify(opts.mapping));
    const url = `${this.base}/api/logs`;
    return new Promise((resolve, reject) => {
      const xhr = new XMLHttpRequest();
      xhr.open("POST", url);
      xhr.setRequestHeader("Accept", "application/json");
      xhr.upload.onprogress = (e) => { if (e.lengthComputable) opts.onProgress?.(e.loaded / e.total); };
      xhr.upload.onload = () => { opts.onProgress?.(1); opts.onSent?.(); };
      xhr.onerror = () => reject(new ApiError(0, { detail: "the upload failed: cannot reach the server" }));
      xhr.onload = async () => {
        this.emit({ method: "POST", url, done: true, status: xhr.status });
        if (xhr.status >= 200 && xhr.status < 300) {
          try { resolve(JSON.parse(xhr.responseText) as LogCreated); } catch { reject(new ApiError(xhr.status, { detail: "the server's answer was not JSON" })); }
        } else {
          reject(await errorFromBody(xhr.status, xhr.responseText));
        }
      };
      opts.signal?.addEventListener("abort", () => xhr.abort());
      xhr.onabort = () => reject(new DOMException("upload cancelled", "AbortError"));
      this.emit({ method: "POST", url, done: false });
      xhr.send(form);
    });
  }
}

export interface UploadOptions {
  name?: string;
  public?: boolean;
  mapping?: ColumnMapping;
  onProgress?: (fraction: number) => void;
  onSent?: () => void;
  signal?: AbortSignal;
}

export interface StrobeQuery {
  runIds: string[];
  t0: number | null;
  t1: number | null;
  refsDeg: number[];
  /** "truth" | "mag" | "run:<id>" */
  reference: string;
}

/**
 * The app's root path without the trailing slash ("" at the server's root, "/dizzy" behind a
 * proxy at /dizzy/): the page is served at the root and at `s/{slug}` below it.
 */
export function appBase(pathname: string): string {
  return pathname.replace(/\/s\/[^/]*\/?$/, "/").replace(/\/[^/]*$/, "");
}

export interface SeriesQuery {
  names: string[];
  t0?: number;
  t1?: number;
  maxPoints?: number;
}

export function seriesQuery(q: SeriesQuery): string {
  const p = new URLSearchParams({ names: q.names.join(",") });
  if (q.t0 !== undefined && Number.isFinite(q.t0)) p.set("t0", String(q.t0));
  if (q.t1 !== undefined && Number.isFinite(q.t1)) p.set("t1", String(q.t1));
  if (q.maxPoints !== undefined) p.set("max_points", String(Math.max(2, Math.round(q.maxPoints))));
  return p.toString();
}

function enc(s: string): string { return encodeURIComponent(s); }
