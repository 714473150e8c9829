import { describe, expect, it } from "vitest";
import { noMinusZero, strobeQuery, type StrobeSettings } from "./strobe";

const base: StrobeSettings = { strobe_refs: "n", strobe_ref: "auto", strobe_win: null };
const variants = [
  { name: "baseline", color: "#1f77b4", runId: "r1" },
  { name: "full", color: "#d62728", runId: "r2" },
  { name: "vqf", color: "#2ca02c", runId: null },
];

describe("strobeQuery", () => {
  it("defaults to truth when the log has it, else the magnetometer", () => {
    expect(strobeQuery(base, { has_truth: true }, variants, null).query).toMatchObject({ reference: "truth", refsDeg: [0], t0: null, t1: null, runIds: ["r1", "r2"] });
    expect(strobeQuery(base, { has_truth: false }, variants, null).query?.reference).toBe("mag");
  });

  it("follows the zoom window unless one is pinned, and flashes at N/E/S/W", () => {
    const q = strobeQuery({ ...base, strobe_refs: "nesw" }, { has_truth: true }, variants, [33, 39.5]).query!;
    expect([q.t0, q.t1, q.refsDeg]).toEqual([33, 39.5, [0, 90, 180, 270]]);
    const pinned = strobeQuery({ ...base, strobe_win: [10, 20] }, { has_truth: true }, variants, [33, 39.5]).query!;
    expect([pinned.t0, pinned.t1]).toEqual([10, 20]);
  });

  it("measures with a variant by name, falling back with a note when it is not there", () => {
    expect(strobeQuery({ ...base, strobe_ref: "v:full" }, { has_truth: true }, variants, null).query?.reference).toBe("run:r2");
    const missing = strobeQuery({ ...base, strobe_ref: "v:gone" }, { has_truth: false }, variants, null);
    expect(missing.query?.reference).toBe("mag");
    expect(missing.note).toContain("gone");
    const notReady = strobeQuery({ ...base, strobe_ref: "v:vqf" }, { has_truth: true }, variants, null);
    expect(notReady.query?.reference).toBe("truth");
    expect(notReady.note).toContain("not ready");
    expect(strobeQuery({ ...base, strobe_ref: "truth" }, { has_truth: false }, variants, null).note).toContain("no ground truth");
  });

  it("says why when there is nothing to ask yet", () => {
    expect(strobeQuery(base, { has_truth: true }, [], null)).toMatchObject({ query: null, why: "add a variant to strobe it" });
    expect(strobeQuery(base, { has_truth: true }, [variants[2]], null).why).toContain("waiting");
  });

  it("prints a lag that rounds to zero without a sign", () => {
    expect(noMinusZero("-0.0")).toBe("0.0");
    expect(noMinusZero("-0")).toBe("0");
    expect(noMinusZero("-0.5")).toBe("-0.5");
  });
});
