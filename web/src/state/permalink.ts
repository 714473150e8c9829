/**
 * The permalink codec: one typed, versioned `ViewState`, in the URL hash and in the
 * server's `/api/views` records. Decoding never throws: unknown keys and bad values are
 * dropped and reported as `notices` (shown to the user).
 *
 * Hash format (v=2):
 *   v=2&log=<id>&t0=<s>&t1=<s>&c=<s>&p=<panel,panel>&rmax=1&xy=0
 *   &a0=<preset>&a0.name=<label>&a0.color=<#rrggbb>&a0.<param>=<value>&a1=...
 *   &3d=0&cam=<px,py,pz,lx,ly,lz,ux,uy,uz>&sp=<speed>
 *   &st=1&st.refs=nesw&st.ref=<auto|truth|mag|v:<variant name>>&st.win=<t0,t1>
 * `aN.<param>` is an override of the preset's parameter (numbers, true/false, enum strings).
 * Fields, and the version that added them:
 *   v, log, t0, t1, c, p, aN, aN.name, aN.color, aN.<param>, rmax, xy  — added in v1
 *   3d, cam, sp, st, st.refs, st.ref, st.win                            — added in v2
 * In the server record the v2 fields live in `ui` (view3d, camera, speed, strobe,
 * strobe_refs, strobe_ref, strobe_win).
 */
import type { Overrides, ParamSchema, ParamValue } from "../api/types";

export const VIEW_VERSION = 2;

export interface VariantState {
  /** What the user calls it (unique in a view). */
  name: string;
  /** A preset name from /api/variants. */
  preset: string;
  /** Parameters changed from the preset. */
  overrides: Overrides;
  /** CSS colour "#rrggbb", fixed for the variant's life. */
  color: string;
}

/** A 3D camera in the viewer's world frame (ENU, m), as the server's scenes take it. */
export interface CameraState {
  position: [number, number, number];
  look_at: [number, number, number];
  up_direction: [number, number, number];
}

/** Which headings fire a strobe flash: north only, or the four cardinal points. */
export type StrobeRefs = "n" | "nesw";

export interface UiState {
  /** Show rmat ×16384 (MatrixPilot's RMAX) as in the note's figures. */
  rmax: boolean;
  /** Show the XY roll-pitch trajectory plot. */
  xy: boolean;
  /** Show the 3D view (added in v2). */
  view3d: boolean;
  /** The 3D camera (null: the viewer's default framing) (added in v2). */
  camera: CameraState | null;
  /** Playback speed, × real time (added in v2). */
  speed: number;
  /** Show the strobe panel (added in v2). */
  strobe: boolean;
  /** Strobe reference headings (added in v2). */
  strobe_refs: StrobeRefs;
  /** What the flashes are measured with: "auto" (truth if the log has it, else the
   *  magnetometer), "truth", "mag", or "v:<variant name>" (added in v2). */
  strobe_ref: string;
  /** Strobe window, s (null: follow the zoom window) (added in v2). */
  strobe_win: [number, number] | null;
}

export interface ViewState {
  log_id: string | null;
  variants: VariantState[];
  /** Visible time window, s (null = whole log). */
  t0: number | null;
  t1: number | null;
  /** Cursor time, s. */
  cursor: number | null;
  /** Visible panel ids in order (null = the catalogue's defaults). */
  panels: string[] | null;
  ui: UiState;
}

export interface DecodeOptions {
  /** Known preset names; others are dropped. */
  presets?: readonly string[];
  /** DcmParams' JSON schema; overrides of unknown parameters or of the wrong type are dropped. */
  schema?: ParamSchema;
  /** A preset's own parameter schema (peers have theirs); falls back to `schema`. */
  schemaFor?: (preset: string) => ParamSchema | undefined;
  /** Known panel ids; others are dropped. */
  panelIds?: readonly string[];
}

export interface Decoded {
  state: ViewState;
  notices: string[];
}

export const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"];

export function emptyState(): ViewState {
  return { log_id: null, variants: [], t0: null, t1: null, cursor: null, panels: null, ui: defaultUi() };
}

export function defaultUi(): UiState {
  return {
    rmax: false, xy: true, view3d: true, camera: null, speed: 1,
    strobe: false, strobe_refs: "n", strobe_ref: "auto", strobe_win: null,
  };
}

const COLOR_RE = /^#[0-9a-fA-F]{6}$/;
const ID_RE = /^[A-Za-z0-9_.\-~]{1,128}$/;
const NAME_MAX = 60;
const MAX_VARIANTS = 12;

/** Parse a number the way the URL holds it; null when it is not a finite number. */
function num(v: unknown): number | null {
  if (typeof v === "number") return Number.isFinite(v) ? v : null;
  if (typeof v !== "string" || v.trim() === "") return null;
  const x = Number(v);
  return Number.isFinite(x) ? x : null;
}

function fmtNum(x: number): string {
  // Enough digits for a 1-hour log at 1 kHz; no exponent noise for ordinary values.
  return String(Number(x.toPrecision(10)));
}

function parseScalar(raw: string): ParamValue {
  if (raw === "true") return true;
  if (raw === "false") return false;
  const x = num(raw);
  return x === null ? raw : x;
}

function checkOverride(name: string, value: unknown, schema: ParamSchema | undefined): { ok: true; value: ParamValue } | { ok: false; why: string } {
  if (typeof value !== "number" && typeof value !== "boolean" && typeof value !== "string") return { ok: false, why: "not a number, true/false or name" };
  if (typeof value === "number" && !Number.isFinite(value)) return { ok: false, why: "not a finite number" };
  if (!schema) return { ok: true, value };
  const prop = schema.properties[name];
  if (!prop) return { ok: false, why: "unknown parameter" };
  if (prop.enum) {
    return typeof value === "string" && prop.enum.includes(value) ? { ok: true, value } : { ok: false, why: `must be one of ${prop.enum.join(", ")}` };
  }
  switch (prop.type) {
    case "boolean":
      return typeof value === "boolean" ? { ok: true, value } : { ok: false, why: "must be true or false" };
    case "number":
    case "integer": {
      const x = typeof value === "number" ? value : typeof value === "string" ? num(value) : null;
      if (x === null) return { ok: false, why: "must be a number" };
      return { ok: true, value: prop.type === "integer" ? Math.round(x) : x };
    }
    default:
      return { ok: true, value };
  }
}

/** Validate an untrusted object (from the hash or a server record) into a ViewState. */
export function sanitize(raw: unknown, opts: DecodeOptions = {}): Decoded {
  const notices: string[] = [];
  const state = emptyState();
  if (!raw || typeof raw !== "object" || Array.isArray(raw)) {
    if (raw !== undefined && raw !== null) notices.push("the saved view was not readable and was ignored");
    return { state, notices };
  }
  const r = raw as Record<string, unknown>;
  const known = new Set(["v", "log_id", "variants", "t0", "t1", "cursor", "panels", "ui"]);
  for (const key of Object.keys(r)) if (!known.has(key)) notices.push(`ignored unknown setting "${key}"`);

  const v = r.v === undefined ? VIEW_VERSION : num(r.v);
  if (v === null || v < 1) notices.push(`unknown link version "${String(r.v)}"; read as v${VIEW_VERSION}`);
  else if (v > VIEW_VERSION) notices.push(`this link was made by a newer Dizzy (v${v}); settings it does not know were dropped`);

  if (r.log_id !== undefined && r.log_id !== null) {
    if (typeof r.log_id === "string" && ID_RE.test(r.log_id)) state.log_id = r.log_id;
    else notices.push("ignored a malformed log id");
  }

  for (const key of ["t0", "t1", "cursor"] as const) {
    if (r[key] === undefined || r[key] === null) continue;
    const x = num(r[key]);
    if (x === null) notices.push(`ignored ${key}: "${String(r[key])}" is not a number`);
    else state[key] = x;
  }
  if (state.t0 !== null && state.t1 !== null && !(state.t1 > state.t0)) {
    notices.push(`ignored the time window ${state.t0}..${state.t1}: it is empty`);
    state.t0 = null;
    state.t1 = null;
  }

  if (r.panels !== undefined && r.panels !== null) {
    if (Array.isArray(r.panels)) {
      const ids: string[] = [];
      for (const p of r.panels) {
        if (typeof p !== "string") continue;
        if (opts.panelIds && !opts.panelIds.includes(p)) notices.push(`ignored unknown panel "${p}"`);
        else if (!ids.includes(p)) ids.push(p);
      }
      // An empty list means "the defaults" (the server stores [] for them).
      state.panels = ids.length ? ids : null;
    } else notices.push("ignored a malformed panel list");
  }

  if (r.ui && typeof r.ui === "object") sanitizeUi(r.ui as Record<string, unknown>, state.ui, notices);

  if (r.variants !== undefined) {
    if (!Array.isArray(r.variants)) notices.push("ignored a malformed variant list");
    else sanitizeVariants(r.variants, opts, state, notices);
  }
  return { state, notices };
}

function bool(val: unknown): boolean | null {
  if (val === true || val === "1" || val === 1 || val === "true") return true;
  if (val === false || val === "0" || val === 0 || val === "false") return false;
  return null;
}

function vec3(val: unknown): [number, number, number] | null {
  if (!Array.isArray(val) || val.length !== 3) return null;
  const xs = val.map(num);
  return xs.every((x) => x !== null) ? (xs as [number, number, number]) : null;
}

/** A camera from `{position, look_at, up_direction}` or the hash's nine numbers. */
export function parseCamera(val: unknown): CameraState | null {
  if (typeof val === "string") {
    const xs = val.split(",").map(num);
    if (xs.length !== 9 || xs.some((x) => x === null)) return null;
    const n = xs as number[];
    return checkCamera({ position: [n[0], n[1], n[2]], look_at: [n[3], n[4], n[5]], up_direction: [n[6], n[7], n[8]] });
  }
  if (!val || typeof val !== "object") return null;
  const c = val as Record<string, unknown>;
  const position = vec3(c.position);
  const look_at = vec3(c.look_at);
  const up_direction = c.up_direction === undefined ? [0, 0, 1] as [number, number, number] : vec3(c.up_direction);
  if (!position || !look_at || !up_direction) return null;
  return checkCamera({ position, look_at, up_direction });
}

function checkCamera(c: CameraState): CameraState | null {
  const same = c.position.every((x, i) => x === c.look_at[i]);
  const noUp = c.up_direction.every((x) => x === 0);
  const huge = [...c.position, ...c.look_at].some((x) => Math.abs(x) > 1e5);
  return same || noUp || huge ? null : c;
}

function sanitizeUi(ui: Record<string, unknown>, out: UiState, notices: string[]): void {
  for (const [k, val] of Object.entries(ui)) {
    const bad = () => notices.push(`ignored ${k}="${typeof val === "object" ? JSON.stringify(val) : String(val)}"`);
    switch (k) {
      case "rmax": case "xy": case "view3d": case "strobe": {
        const b = bool(val);
        if (b === null) bad(); else out[k] = b;
        break;
      }
      case "camera": {
        if (val === null) break;
        const c = parseCamera(val);
        if (c) out.camera = c; else bad();
        break;
      }
      case "speed": {
        const x = num(val);
        if (x === null || x <= 0 || x > 100) bad(); else out.speed = x;
        break;
      }
      case "strobe_refs":
        if (val === "n" || val === "nesw") out.strobe_refs = val; else bad();
        break;
      case "strobe_ref":
        if (typeof val === "string" && /^(auto|truth|mag|v:.{1,60})$/.test(val)) out.strobe_ref = val; else bad();
        break;
      case "strobe_win": {
        if (val === null) break;
        const xs = typeof val === "string" ? val.split(",").map(num) : Array.isArray(val) ? val.map(num) : [];
        if (xs.length === 2 && xs[0] !== null && xs[1] !== null && xs[1] > xs[0]) out.strobe_win = [xs[0], xs[1]];
        else bad();
        break;
      }
      default:
        notices.push(`ignored unknown display option "${k}"`);
    }
  }
}

function sanitizeVariants(list: unknown[], opts: DecodeOptions, state: ViewState, notices: string[]): void {
  const names = new Set<string>();
  for (const [i, item] of list.entries()) {
    if (state.variants.length >= MAX_VARIANTS) {
      notices.push(`only the first ${MAX_VARIANTS} variants were kept`);
      break;
    }
    if (!item || typeof item !== "object") {
      notices.push(`ignored variant ${i + 1}: not readable`);
      continue;
    }
    const it = item as Record<string, unknown>;
    const preset = typeof it.preset === "string" ? it.preset : "";
    if (!preset || (opts.presets && !opts.presets.includes(preset))) {
      notices.push(`ignored variant ${i + 1}: unknown preset "${preset}"`);
      continue;
    }
    let name = typeof it.name === "string" && it.name.trim() ? it.name.trim().slice(0, NAME_MAX) : preset;
    const base = name;
    for (let k = 2; names.has(name); k++) name = `${base} (${k})`;
    names.add(name);
    let color = typeof it.color === "string" && COLOR_RE.test(it.color) ? it.color.toLowerCase() : "";
    if (!color) {
      if (it.color !== undefined) notices.push(`variant "${name}": ignored colour "${String(it.color)}"`);
      color = PALETTE[state.variants.length % PALETTE.length];
    }
    const overrides: Overrides = {};
    if (it.overrides && typeof it.overrides === "object" && !Array.isArray(it.overrides)) {
      for (const [k, val] of Object.entries(it.overrides as Record<string, unknown>)) {
        const c = checkOverride(k, val, opts.schemaFor?.(preset) ?? opts.schema);
        if (c.ok) overrides[k] = c.value;
        else notices.push(`variant "${name}": ignored ${k}=${String(val)} (${c.why})`);
      }
    } else if (it.overrides !== undefined) notices.push(`variant "${name}": ignored malformed overrides`);
    state.variants.push({ name, preset, overrides, color });
  }
}

/** The plain object stored by POST /api/views (and read back by `sanitize`). */
export function toRecord(state: ViewState): Record<string, unknown> {
  return {
    v: VIEW_VERSION,
    log_id: state.log_id,
    variants: state.variants.map((x) => ({ name: x.name, preset: x.preset, overrides: { ...x.overrides }, color: x.color })),
    t0: state.t0,
    t1: state.t1,
    cursor: state.cursor,
    panels: state.panels ?? [],
    ui: { ...state.ui, camera: state.ui.camera ? { ...state.ui.camera } : null, strobe_win: state.ui.strobe_win ? [...state.ui.strobe_win] : null },
  };
}

/** ViewState -> "v=1&log=...". */
export function encode(state: ViewState): string {
  const p = new URLSearchParams();
  p.set("v", String(VIEW_VERSION));
  if (state.log_id) p.set("log", state.log_id);
  if (state.t0 !== null) p.set("t0", fmtNum(state.t0));
  if (state.t1 !== null) p.set("t1", fmtNum(state.t1));
  if (state.cursor !== null) p.set("c", fmtNum(state.cursor));
  if (state.panels !== null) p.set("p", state.panels.join(","));
  if (state.ui.rmax) p.set("rmax", "1");
  if (!state.ui.xy) p.set("xy", "0");
  const ui = state.ui;
  if (!ui.view3d) p.set("3d", "0");
  if (ui.camera) p.set("cam", [...ui.camera.position, ...ui.camera.look_at, ...ui.camera.up_direction].map((x) => String(Number(x.toPrecision(6)))).join(","));
  if (ui.speed !== 1) p.set("sp", fmtNum(ui.speed));
  if (ui.strobe) p.set("st", "1");
  if (ui.strobe_refs !== "n") p.set("st.refs", ui.strobe_refs);
  if (ui.strobe_ref !== "auto") p.set("st.ref", ui.strobe_ref);
  if (ui.strobe_win) p.set("st.win", ui.strobe_win.map(fmtNum).join(","));
  state.variants.forEach((x, i) => {
    p.set(`a${i}`, x.preset);
    if (x.name !== x.preset) p.set(`a${i}.name`, x.name);
    p.set(`a${i}.color`, x.color);
    for (const [k, val] of Object.entries(x.overrides)) p.set(`a${i}.${k}`, typeof val === "number" ? fmtNum(val) : String(val));
  });
  return p.toString();
}

/** "v=1&log=..." (with or without a leading # or ?) -> ViewState; never throws. */
export function decode(text: string, opts: DecodeOptions = {}): Decoded {
  let params: URLSearchParams;
  try {
    params = new URLSearchParams(text.replace(/^[#?]/, ""));
  } catch {
    return { state: emptyState(), notices: ["the link's settings were not readable"] };
  }
  const raw: Record<string, unknown> = {};
  const ui: Record<string, unknown> = {};
  const variants = new Map<number, Record<string, unknown> & { overrides: Record<string, unknown> }>();
  const notices: string[] = [];
  const slot = (i: number) => {
    let s = variants.get(i);
    if (!s) { s = { overrides: {} }; variants.set(i, s); }
    return s;
  };
  for (const [key, value] of params) {
    const m = /^a(\d{1,2})(?:\.([A-Za-z_][A-Za-z0-9_]*))?$/.exec(key);
    if (m) {
      const s = slot(Number(m[1]));
      if (m[2] === undefined) s.preset = value;
      else if (m[2] === "name" || m[2] === "color") s[m[2]] = value;
      else s.overrides[m[2]] = parseScalar(value);
      continue;
    }
    switch (key) {
      case "v": raw.v = value; break;
      case "log": raw.log_id = value; break;
      case "t0": raw.t0 = value; break;
      case "t1": raw.t1 = value; break;
      case "c": raw.cursor = value; break;
      case "p": raw.panels = value ? value.split(",") : []; break;
      case "rmax": case "xy": ui[key] = value; break;
      case "3d": ui.view3d = value; break;
      case "cam": ui.camera = value; break;
      case "sp": ui.speed = value; break;
      case "st": ui.strobe = value; break;
      case "st.refs": ui.strobe_refs = value; break;
      case "st.ref": ui.strobe_ref = value; break;
      case "st.win": ui.strobe_win = value; break;
      default: notices.push(`ignored unknown link setting "${key}"`);
    }
  }
  if (Object.keys(ui).length) raw.ui = ui;
  if (variants.size) {
    raw.variants = [...variants.entries()].sort((a, b) => a[0] - b[0]).map(([, s]) => s);
  }
  const out = sanitize(raw, opts);
  return { state: out.state, notices: [...notices, ...out.notices] };
}

/** Structural equality of two states (the URL only changes when this is false). */
export function sameState(a: ViewState, b: ViewState): boolean {
  return encode(a) === encode(b);
}
