import { describe, expect, it } from "vitest";
import type { ParamSchema } from "../api/types";
import { decode, defaultUi, emptyState, encode, parseCamera, sanitize, toRecord, VIEW_VERSION, type ViewState } from "./permalink";

const schema: ParamSchema = {
  properties: {
    kp_rp: { type: "number", default: 0.142, description: "Roll-pitch proportional gain, 1/s." },
    dizzy_proof: { type: "boolean", default: false },
    update: { type: "string", enum: ["linear", "tan_boost", "exact"], default: "linear" },
  },
};
const opts = { presets: ["baseline", "boosted", "full"], schema, panelIds: ["rmat_z", "gyro"] };

const sample: ViewState = {
  log_id: "abc_123",
  variants: [
    { name: "baseline", preset: "baseline", overrides: {}, color: "#1f77b4" },
    { name: "hot gains", preset: "boosted", overrides: { kp_rp: 0.2, dizzy_proof: false, update: "exact" }, color: "#d62728" },
  ],
  t0: 12.5, t1: 99.25, cursor: 40.125,
  panels: ["rmat_z", "gyro"],
  ui: {
    rmax: true, xy: false, view3d: true, speed: 0.25,
    camera: { position: [1.5, -6, 3.25], look_at: [0, 0.5, 0], up_direction: [0, 0, 1] },
    strobe: true, strobe_refs: "nesw", strobe_ref: "v:hot gains", strobe_win: [33, 39.5],
  },
};

describe("permalink codec", () => {
  it("round-trips a full state through the hash", () => {
    const text = encode(sample);
    expect(text).toContain(`v=${VIEW_VERSION}`);
    expect(text).toContain("a1.kp_rp=0.2");
    const { state, notices } = decode(`#${text}`, opts);
    expect(notices).toEqual([]);
    expect(state).toEqual(sample);
  });

  it("round-trips through the server record", () => {
    const { state, notices } = sanitize(JSON.parse(JSON.stringify(toRecord(sample))), opts);
    expect(notices).toEqual([]);
    expect(state).toEqual(sample);
  });

  it("reads the style guide's example link", () => {
    const { state, notices } = decode("#v=1&log=x&a0=boosted&a0.kp_rp=0.2", opts);
    expect(notices).toEqual([]);
    expect(state.variants).toHaveLength(1);
    expect(state.variants[0]).toMatchObject({ name: "boosted", preset: "boosted", overrides: { kp_rp: 0.2 } });
  });

  it("drops unknown keys and bad values with notices, never throws", () => {
    const { state, notices } = decode(
      "v=1&log=ok&zzz=1&t0=abc&t1=5&c=NaN&p=rmat_z,nope&rmax=maybe&a0=nosuch&a1=full&a1.kp_rpp=3&a1.dizzy_proof=7&a1.update=warp&a1.color=red",
      opts,
    );
    expect(state.log_id).toBe("ok");
    expect(state.t0).toBeNull();
    expect(state.t1).toBe(5);
    expect(state.cursor).toBeNull();
    expect(state.panels).toEqual(["rmat_z"]);
    expect(state.ui.rmax).toBe(false);
    expect(state.variants).toHaveLength(1);
    expect(state.variants[0].preset).toBe("full");
    expect(state.variants[0].overrides).toEqual({});
    expect(state.variants[0].color).toMatch(/^#[0-9a-f]{6}$/);
    const text = notices.join("\n");
    for (const word of ["zzz", "t0", "nope", "rmax", "nosuch", "kp_rpp", "dizzy_proof", "update", "red"]) expect(text).toContain(word);
  });

  it("survives garbage", () => {
    for (const junk of ["", "#", "%%%", "a0", "a99.kp_rp=1", "v=99&log=../../etc", "t0=5&t1=1", "\u0000\uffff"]) {
      expect(() => decode(junk, opts)).not.toThrow();
    }
    for (const junk of [null, 3, "x", [], { variants: "x" }, { variants: [null, 3, {}] }, { ui: 5 }]) {
      expect(() => sanitize(junk, opts)).not.toThrow();
    }
    expect(decode("t0=5&t1=1", opts).state.t0).toBeNull();
    expect(decode("v=99", opts).notices.join()).toContain("newer");
    expect(decode("log=../../etc", opts).state.log_id).toBeNull();
  });

  it("keeps variant names unique", () => {
    const { state } = decode("a0=full&a1=full&a2=full&a2.name=full", opts);
    expect(state.variants.map((v) => v.name)).toEqual(["full", "full (2)", "full (3)"]);
  });

  it("without a schema keeps typed overrides", () => {
    const { state } = decode("a0=x&a0.kp_rp=0.5&a0.autocal=true&a0.update=exact");
    expect(state.variants[0].overrides).toEqual({ kp_rp: 0.5, autocal: true, update: "exact" });
  });

  it("encodes the empty state compactly", () => {
    expect(encode(emptyState())).toBe(`v=${VIEW_VERSION}`);
  });

  it("carries the 3D camera, playback speed and strobe settings (v2)", () => {
    const text = encode(sample);
    for (const part of ["cam=1.5%2C-6%2C3.25%2C0%2C0.5%2C0%2C0%2C0%2C1", "sp=0.25", "st=1", "st.refs=nesw", "st.ref=v%3Ahot+gains", "st.win=33%2C39.5"]) {
      expect(text).toContain(part);
    }
    expect(encode(emptyState())).not.toMatch(/cam=|sp=|st/);
    const rec = JSON.parse(JSON.stringify(toRecord(sample))) as { ui: Record<string, unknown> };
    expect(rec.ui.camera).toEqual({ position: [1.5, -6, 3.25], look_at: [0, 0.5, 0], up_direction: [0, 0, 1] });
    expect(JSON.stringify(rec).length).toBeLessThan(16 * 1024); // the server caps ui at 16 kB
  });

  it("reads v1 links with the v2 defaults, and drops bad v2 values with notices", () => {
    const v1 = decode("v=1&log=x&a0=full&rmax=1", opts);
    expect(v1.notices).toEqual([]);
    expect(v1.state.ui).toEqual({ ...defaultUi(), rmax: true });
    const bad = decode("v=2&log=x&cam=1,2,3&sp=-2&st=yes&st.refs=ne&st.ref=sun&st.win=5,1&3d=0", opts);
    expect(bad.state.ui).toEqual({ ...defaultUi(), view3d: false });
    const text = bad.notices.join("\n");
    for (const word of ["camera", "speed", "strobe", "strobe_refs", "strobe_ref", "strobe_win"]) expect(text).toContain(word);
  });

  it("refuses degenerate cameras", () => {
    expect(parseCamera("1,1,1,1,1,1,0,0,1")).toBeNull(); // looks at itself
    expect(parseCamera("0,-5,2,0,0,0,0,0,0")).toBeNull(); // no up
    expect(parseCamera({ position: [0, -5, 2], look_at: [0, 0, 0] })).toEqual({ position: [0, -5, 2], look_at: [0, 0, 0], up_direction: [0, 0, 1] });
    expect(parseCamera({ position: [0, "x", 2], look_at: [0, 0, 0] })).toBeNull();
  });

  it("checks a peer's overrides against its own schema", () => {
    const vqfSchema: ParamSchema = { properties: { tau_acc_s: { type: "number", default: 3 } } };
    const o = { ...opts, presets: [...opts.presets, "vqf"], schemaFor: (p: string) => (p === "vqf" ? vqfSchema : schema) };
    const { state, notices } = decode("a0=vqf&a0.tau_acc_s=2&a0.kp_rp=1&a1=full&a1.kp_rp=0.3", o);
    expect(state.variants[0].overrides).toEqual({ tau_acc_s: 2 });
    expect(state.variants[1].overrides).toEqual({ kp_rp: 0.3 });
    expect(notices.join()).toContain("kp_rp");
  });
});
