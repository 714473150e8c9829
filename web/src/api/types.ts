/**
 * Types of the Dizzy HTTP API (server/schemas.py). Written by hand (openapi-typescript 7 does
 * not accept TypeScript 6 yet); tests/web/test_web_api_types.py holds every interface below that
 * names a server schema (`@schema Name`) to that schema's properties in the app's OpenAPI, so
 * a field added, renamed or dropped on either side fails a test.
 */

export type ParamValue = number | boolean | string;
export type Overrides = Record<string, ParamValue>;

/** @schema HealthPublic */
export interface Health {
  status: string;
  version: string;
}

/** @schema PresetPublic */
export interface Preset {
  name: string;
  /** DCM preset or peer estimator. */
  kind: VariantKind;
  description: string;
  params: Record<string, ParamValue>;
  /** This entry's own parameter schema (the peers' differ from the DCM's). */
  param_schema: ParamSchema;
  /** For a saved custom variant: the preset or peer it was derived from. */
  base?: string | null;
}

export type VariantKind = "dcm" | "vqf" | "vqf_offline" | "fusion";

/** One property of DcmParams' JSON schema (the docstring is `description`). */
export interface ParamProperty {
  type?: "number" | "integer" | "boolean" | "string";
  default?: ParamValue;
  description?: string;
  enum?: string[];
  title?: string;
  minimum?: number;
  maximum?: number;
}

export interface ParamSchema {
  properties: Record<string, ParamProperty>;
  [key: string]: unknown;
}

export interface SeriesDoc {
  unit: string;
  description: string;
}

/** @schema VariantsPublic */
export interface VariantsInfo {
  version: string;
  presets: Preset[];
  param_schema: ParamSchema;
  series: Record<string, SeriesDoc>;
}

/** @schema LogPublic */
export interface LogInfo {
  id: string;
  name: string;
  format: string;
  n_samples: number;
  duration_s: number;
  rate_hz: number;
  sensors: string[];
  has_truth: boolean;
  replayable: boolean;
  warnings: string[];
  columns: string[];
  public: boolean;
  sample: boolean;
  created_at: string;
}

/** @schema LogCreated */
export interface LogCreated extends LogInfo {
  delete_token: string;
}

export interface ColumnMapping {
  t?: string;
  t_unit?: "s" | "ms" | "us" | "ns";
  gyro?: [string, string, string];
  gyro_unit?: "rad/s" | "deg/s";
  accel?: [string, string, string];
  accel_unit?: "g" | "m/s^2";
  mag?: [string, string, string];
  frame?: string;
}

/** @schema SeriesResponse */
export interface SeriesResponse {
  t: number[];
  series: Record<string, (number | null)[] | null>;
  t0: number;
  t1: number;
  n_total: number;
  decimated: boolean;
}

/** @schema VariantSpec */
export interface VariantSpec {
  preset: string;
  overrides: Overrides;
}

/** @schema RunCreate */
export interface RunCreate {
  log_id: string;
  variant: string | VariantSpec;
  init?: "sensors" | "identity";
}

/** @schema RunPublic */
export interface RunInfo {
  run_id: string;
  log_id: string;
  preset: string;
  /** "dcm" or the peer. */
  kind: string;
  /** The series this run serves at /series (the DCM's and the peers' differ). */
  series: string[];
  overrides: Overrides;
  params: Record<string, ParamValue>;
  version: string;
  init: string;
  cached: boolean;
}

export interface RunMetrics {
  tilt_rmse_deg: number | null;
  tilt_max_deg: number | null;
  heading_rmse_deg: number | null;
  heading_max_deg: number | null;
  recover_s: number | null;
  spin_end_s: number | null;
}

/** @schema PermalinkCreated */
export interface ViewCreated {
  slug: string;
  url: string;
}

/** @schema PermalinkPublic */
export interface ViewRecord {
  slug: string;
  state: unknown;
  version: string;
  current_version: string;
  version_changed: boolean;
  /** The full parameter set of each variant when the view was shared. */
  params: Record<string, ParamValue>[];
}

/** A camera in the 3D viewer's world frame (ENU: x East, y North, z Up; m). */
/** @schema CameraPublic */
export interface Camera {
  position: [number, number, number];
  look_at: [number, number, number];
  up_direction?: [number, number, number];
}

/** @schema SceneCreate */
export interface SceneCreate {
  log_id: string;
  run_ids: string[];
  truth?: boolean;
  labels?: string[] | null;
  colors?: string[] | null;
  turntable?: boolean | null;
  t?: number | null;
  camera?: Camera | null;
  /** viser's dark theme (the dashboard's own theme). */
  dark?: boolean;
}

/** @schema BodyPublic */
export interface SceneBody {
  key: string;
  label: string;
  color: string;
  kind: string;
}

/** @schema ScenePublic */
export interface SceneInfo {
  token: string;
  /** The iframe's src, relative to the app's root: "viser/<token>/". */
  url: string;
  log_id: string;
  bodies: SceneBody[];
  t_range: [number, number];
  t: number;
  clients: number;
  camera: Camera | null;
}

/** @schema SceneTimeSet */
export interface SceneTimeSet {
  t: number;
  /** Server time to pose every board (all clients of the view), ms. */
  frame_ms: number | null;
}

/** @schema ClientView */
export interface SceneClient {
  client_id: number;
  t: number | null;
  wxyz: Record<string, number[] | null>;
  camera: Camera | null;
}

export interface StrobeFlash {
  t: number;
  /** Where the LED shows: the reference heading at the flash, deg [0, 360). */
  angle_deg: number;
  /** The reference heading the estimate crossed, deg. */
  target_deg: number;
  lag_deg: number;
}

export interface StrobeRun {
  label: string;
  reference_label: string;
  refs_deg: number[];
  flashes: StrobeFlash[];
  n_flashes: number;
  mean_lag_deg: number | null;
  mean_lag_ms: number | null;
  spread_deg: number | null;
  mean_rate_dps: number | null;
  notes: string[];
}

/** GET /api/strobe (a plain dict on the server: estimator.strobe's to_dict plus labels). */
export interface StrobeResponse {
  log_id: string;
  reference: string;
  reference_label: string;
  refs_deg: number[];
  t0: number | null;
  t1: number | null;
  runs: Record<string, StrobeRun>;
}

/** The server's 4xx body. */
/** @schema ErrorBody */
export interface ErrorBody {
  detail: string;
  line?: number | null;
  column?: string | number | null;
  field?: string | null;
}
