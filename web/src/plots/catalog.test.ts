import { describe, expect, it } from "vitest";
import { CATALOG, PANEL_IDS, PEER_SERIES, defaultPanelIds, missingRequirement, seriesNeeded, visiblePanels } from "./catalog";

const RUN_SERIES = new Set([
  ...Array.from({ length: 9 }, (_, i) => `r${i}`),
  ..."xyz".split("").flatMap((a) => [`wI_${a}`, `wP_${a}`, `gain_${a}`, `erp_${a}`, `eyaw_${a}`]),
  "spin_dps", "boost", "tilt_err_deg", "heading_err_deg",
  // the peers' own (estimator/peers.py PEER_SERIES_DOCS)
  "bias_x", "bias_y", "bias_z", "bias_sigma_dps", "rest", "mag_dist", "mag_delta_deg",
  "acc_error_deg", "mag_error_deg", "acc_ignored", "mag_ignored",
]);
const LOG_SERIES = new Set(["gx", "gy", "gz", "ax", "ay", "az", "mx", "my", "mz", ...Array.from({ length: 9 }, (_, i) => `r${i}`)]);

describe("plot catalogue", () => {
  it("has unique ids and only series names of the API's vocabulary", () => {
    expect(new Set(PANEL_IDS).size).toBe(PANEL_IDS.length);
    for (const p of CATALOG) {
      expect(p.series.length).toBeGreaterThan(0);
      if (p.labels) expect(p.labels).toHaveLength(p.series.length);
      for (const s of p.series) expect((p.source === "run" ? RUN_SERIES : LOG_SERIES).has(s), `${p.id}: ${s}`).toBe(true);
      expect(p.absentReason.length).toBeGreaterThan(5);
    }
  });

  it("shows the note's figures by default", () => {
    expect(defaultPanelIds()).toEqual(
      expect.arrayContaining(["rmat_z", "rmat_5", "omega_i", "omega_p", "gyro", "gains", "spin", "boost", "tilt_err", "heading_err"]),
    );
  });

  it("keeps catalogue order whatever the requested order", () => {
    expect(visiblePanels(["gyro", "rmat_z"]).map((p) => p.id)).toEqual(["rmat_z", "gyro"]);
    expect(visiblePanels(null).length).toBe(defaultPanelIds().length);
  });

  it("collects the series to fetch, with r6/r7 for the XY plot", () => {
    const need = seriesNeeded(visiblePanels(["gyro", "spin"]));
    expect(need.log).toEqual(["gx", "gy", "gz"]);
    expect(need.run).toEqual(expect.arrayContaining(["spin_dps", "r6", "r7"]));
  });

  it("gives a one-line reason when the log lacks what a panel needs", () => {
    const noTruth = { sensors: ["gyro", "accel"], has_truth: false, replayable: true };
    const tilt = CATALOG.find((p) => p.id === "tilt_err")!;
    expect(missingRequirement(tilt, noTruth)).toBe("this log has no ground truth");
    expect(missingRequirement(CATALOG.find((p) => p.id === "mag")!, noTruth)).toContain("magnetometer");
    expect(missingRequirement(CATALOG.find((p) => p.id === "rmat_z")!, noTruth)).toBeNull();
  });

  it("keeps the peers' own panels apart from the DCM's", () => {
    for (const p of CATALOG.filter((c) => c.group === "peer")) expect(p.onlyWhenPresent, p.id).toBe(true);
    expect(PEER_SERIES.has("bias_x") && PEER_SERIES.has("acc_error_deg")).toBe(true);
    for (const dcm of ["r6", "wI_x", "spin_dps", "tilt_err_deg"]) expect(PEER_SERIES.has(dcm)).toBe(false);
  });
});
