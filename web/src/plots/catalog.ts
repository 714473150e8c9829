/**
 * The plot catalogue: every panel of the comparison view, declared as data (STYLE.md rule 11).
 * Adding a panel = adding one entry here; `uplot-panel.ts` renders any entry.
 *
 * `source` says where the series come from: "run" series are drawn once per variant
 * (GET /api/runs/{id}/series), "log" series once (GET /api/logs/{id}/series).
 */
export type SeriesSource = "run" | "log";

export interface PanelSpec {
  id: string;
  title: string;
  /** Unit of the y axis ("" for dimensionless). */
  unit: string;
  source: SeriesSource;
  /** Series names in the API's vocabulary, one line each (per variant for "run"). */
  series: string[];
  /** Short labels for the legend, same order as `series`. */
  labels?: string[];
  group: "attitude" | "feedback" | "sensors" | "calibration" | "truth" | "peer";
  /** Fixed y range (otherwise auto). */
  yRange?: [number, number];
  /** Values may be shown ×16384 (MatrixPilot's RMAX) with the RMAX toggle. */
  rmaxScalable?: boolean;
  /** Run series identical for every variant (e.g. the raw gyro magnitude): draw the first only. */
  sameForAllVariants?: boolean;
  /** What the log must have (from LogInfo.sensors / has_truth / replayable). */
  requires?: ("truth" | "mag" | "onboard" | "replayable")[];
  /** Shown instead of the plot when the series are absent. */
  absentReason: string;
  /** Visible by default. */
  visible: boolean;
  /** Left out (not explained) when no variant in view computes its series: a peer's own. */
  onlyWhenPresent?: boolean;
}

export const RMAX = 16384;

const xyz = (prefix: string) => ["x", "y", "z"].map((a) => `${prefix}${a}`);

export const CATALOG: readonly PanelSpec[] = [
  {
    id: "rmat_z", title: "rmat bottom row r6 r7 r8 (earth vertical in body axes)", unit: "", source: "run",
    series: ["r6", "r7", "r8"], group: "attitude", yRange: [-1.05, 1.05], rmaxScalable: true,
    requires: ["replayable"], absentReason: "this log has no raw gyro/accelerometer to replay", visible: true,
  },
  {
    id: "rmat_5", title: "rmat[5] (earth north · body z)", unit: "", source: "run",
    series: ["r5"], group: "attitude", yRange: [-1.05, 1.05], rmaxScalable: true,
    requires: ["replayable"], absentReason: "this log has no raw gyro/accelerometer to replay", visible: true,
  },
  {
    id: "omega_i", title: "ω_I drift integrators", unit: "rad/s", source: "run",
    series: xyz("wI_"), labels: ["ωI x", "ωI y", "ωI z"], group: "feedback",
    requires: ["replayable"], absentReason: "this log has no raw gyro/accelerometer to replay", visible: true,
  },
  {
    id: "omega_p", title: "ω_P proportional feedback", unit: "rad/s", source: "run",
    series: xyz("wP_"), labels: ["ωP x", "ωP y", "ωP z"], group: "feedback",
    requires: ["replayable"], absentReason: "this log has no raw gyro/accelerometer to replay", visible: true,
  },
  {
    id: "gyro", title: "Gyro signals (raw log)", unit: "rad/s", source: "log",
    series: ["gx", "gy", "gz"], group: "sensors",
    absentReason: "this log has no raw gyro", visible: true,
  },
  {
    id: "gains", title: "Gyro gains (autocal)", unit: "", source: "run",
    series: xyz("gain_"), labels: ["gain x", "gain y", "gain z"], group: "calibration",
    requires: ["replayable"], absentReason: "this log has no raw gyro/accelerometer to replay", visible: true,
  },
  {
    id: "spin", title: "Spin rate |ω_gyro|", unit: "°/s", source: "run",
    series: ["spin_dps"], labels: ["spin"], group: "calibration", sameForAllVariants: true,
    requires: ["replayable"], absentReason: "this log has no raw gyro to replay", visible: true,
  },
  {
    id: "boost", title: "Feedback boost factor f", unit: "", source: "run",
    series: ["boost"], group: "calibration",
    requires: ["replayable"], absentReason: "this log has no raw gyro to replay", visible: true,
  },
  {
    id: "tilt_err", title: "Tilt error against truth", unit: "°", source: "run",
    series: ["tilt_err_deg"], labels: ["tilt err"], group: "truth",
    requires: ["truth", "replayable"], absentReason: "this log has no ground truth", visible: true,
  },
  {
    id: "heading_err", title: "Heading error against truth", unit: "°", source: "run",
    series: ["heading_err_deg"], labels: ["heading err"], group: "truth",
    requires: ["truth", "replayable"], absentReason: "this log has no ground truth", visible: true,
  },
  {
    id: "accel", title: "Accelerometer (raw log)", unit: "g", source: "log",
    series: ["ax", "ay", "az"], group: "sensors",
    absentReason: "this log has no accelerometer", visible: false,
  },
  {
    id: "mag", title: "Magnetometer (raw log)", unit: "", source: "log",
    series: ["mx", "my", "mz"], group: "sensors", requires: ["mag"],
    absentReason: "this log has no magnetometer", visible: false,
  },
  {
    id: "onboard_z", title: "Onboard estimate r6 r7 r8 (logged)", unit: "", source: "log",
    series: ["r6", "r7", "r8"], labels: ["onboard r6", "onboard r7", "onboard r8"], group: "attitude",
    yRange: [-1.05, 1.05], rmaxScalable: true, requires: ["onboard"],
    absentReason: "this log has no onboard attitude estimate", visible: false,
  },
  {
    id: "erp", title: "Roll-pitch error e_rp", unit: "", source: "run",
    series: xyz("erp_"), labels: ["erp x", "erp y", "erp z"], group: "feedback",
    requires: ["replayable"], absentReason: "this log has no raw gyro/accelerometer to replay", visible: false,
  },
  {
    id: "peer_bias", title: "Gyro bias estimate (VQF)", unit: "rad/s", source: "run",
    series: xyz("bias_"), labels: ["bias x", "bias y", "bias z"], group: "peer",
    requires: ["replayable"], absentReason: "this log has no raw gyro to replay", visible: true, onlyWhenPresent: true,
  },
  {
    id: "peer_errors", title: "Sensor disagreement (VQF, Fusion)", unit: "°", source: "run",
    series: ["acc_error_deg", "mag_error_deg", "mag_delta_deg"], labels: ["acc err", "mag err", "mag Δ"], group: "peer",
    requires: ["replayable"], absentReason: "this log has no raw gyro to replay", visible: true, onlyWhenPresent: true,
  },
  {
    id: "peer_flags", title: "Detections (VQF rest / mag disturbance, Fusion rejections)", unit: "", source: "run",
    series: ["rest", "mag_dist", "acc_ignored", "mag_ignored"], labels: ["rest", "mag dist", "acc ignored", "mag ignored"], group: "peer",
    yRange: [-0.1, 1.1], requires: ["replayable"], absentReason: "this log has no raw gyro to replay", visible: true, onlyWhenPresent: true,
  },
];

/** Series only peer estimators compute (a DCM run refuses them). */
export const PEER_SERIES: ReadonlySet<string> = new Set(CATALOG.filter((p) => p.group === "peer").flatMap((p) => p.series));

export const PANEL_IDS: readonly string[] = CATALOG.map((p) => p.id);

export function panelById(id: string): PanelSpec | undefined {
  return CATALOG.find((p) => p.id === id);
}

export function defaultPanelIds(): string[] {
  return CATALOG.filter((p) => p.visible).map((p) => p.id);
}

/** The panels to show, in catalogue order, from a ViewState's list (null = defaults). */
export function visiblePanels(ids: readonly string[] | null): PanelSpec[] {
  const wanted = new Set(ids ?? defaultPanelIds());
  return CATALOG.filter((p) => wanted.has(p.id));
}

/** Every series name a set of panels needs from each source. */
export function seriesNeeded(panels: readonly PanelSpec[]): { run: string[]; log: string[] } {
  const run = new Set<string>();
  const log = new Set<string>();
  for (const p of panels) for (const s of p.series) (p.source === "run" ? run : log).add(s);
  // The XY roll-pitch trajectory reads r6/r7 from the runs.
  run.add("r6");
  run.add("r7");
  return { run: [...run], log: [...log] };
}

export interface LogFacts {
  sensors: string[];
  has_truth: boolean;
  replayable: boolean;
}

/** Why a panel cannot be drawn for this log (null: it can). */
export function missingRequirement(panel: PanelSpec, log: LogFacts): string | null {
  for (const req of panel.requires ?? []) {
    const ok = req === "truth" ? log.has_truth : req === "replayable" ? log.replayable : log.sensors.includes(req);
    if (!ok) return panel.absentReason;
  }
  return null;
}
