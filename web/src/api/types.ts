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
  description: string;
  params: Record<string, ParamValue>;
}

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

/** The server's 4xx body. */
/** @schema ErrorBody */
export interface ErrorBody {
  detail: string;
  line?: number | null;
  column?: string | number | null;
  field?: string | null;
}
