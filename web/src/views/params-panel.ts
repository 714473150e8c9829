/**
 * The variant panel: one row per variant (colour, name, preset, overrides, run status) and a
 * parameter form generated from the chosen entry's own JSON schema (DcmParams for the DCM
 * presets, the peer's for VQF / Fusion; descriptions as tooltips). Peers are offered after the
 * DCM presets, labelled as peers.
 */
import type { Overrides, ParamSchema, ParamValue, Preset, VariantsInfo } from "../api/types";
import { PALETTE, type VariantState } from "../state/permalink";
import { h } from "./dom";

export interface VariantStatus {
  state: "pending" | "ok" | "error";
  message?: string;
  field?: string | null;
  cached?: boolean;
}

export interface VariantPanelContext {
  info: VariantsInfo;
  variants: () => VariantState[];
  status: (v: VariantState) => VariantStatus | undefined;
  change: (next: VariantState[]) => void;
}

export interface VariantPanel {
  el: HTMLElement;
  render(): void;
}

export const KIND_LABEL: Record<string, string> = { vqf: "VQF", vqf_offline: "VQF offline", fusion: "Fusion AHRS" };

export function isPeer(p: Preset | undefined): boolean {
  return !!p?.kind && p.kind !== "dcm";
}

/** The parameter schema of a variant list entry (servers before peers: the DCM's). */
export function schemaOf(info: VariantsInfo, preset: string): ParamSchema {
  return info.presets.find((p) => p.name === preset)?.param_schema ?? info.param_schema;
}

/** `<option>`s for every entry: DCM presets, then peers (and custom variants) in groups. */
export function presetOptions(info: VariantsInfo, selected?: string): HTMLElement[] {
  const opt = (p: Preset) => h("option", { value: p.name, selected: p.name === selected || undefined, title: p.description },
    isPeer(p) ? `${p.name} (peer: ${KIND_LABEL[p.kind!] ?? p.kind})` : p.base ? `${p.name} (custom)` : p.name);
  const dcm = info.presets.filter((p) => !isPeer(p));
  const peers = info.presets.filter((p) => isPeer(p));
  if (!peers.length) return dcm.map(opt);
  return [
    h("optgroup", { label: "MatrixPilot DCM" }, ...dcm.map(opt)),
    h("optgroup", { label: "Peer estimators (not DCM)" }, ...peers.map(opt)),
  ];
}

export function nextColor(used: string[]): string {
  return PALETTE.find((c) => !used.includes(c)) ?? PALETTE[used.length % PALETTE.length];
}

export function uniqueName(base: string, used: string[]): string {
  let name = base;
  for (let k = 2; used.includes(name); k++) name = `${base} ${k}`;
  return name;
}

export function createVariantPanel(ctx: VariantPanelContext): VariantPanel {
  const el = h("section", { class: "variants card", testid: "variant-panel" });
  let editing: number | null = null;
  let toAdd: string | null = null;

  const render = () => {
    const variants = ctx.variants();
    const rows = variants.map((v, i) => variantRow(v, i));
    // Re-rendered whenever a run settles: keep the entry the user picked.
    const presetSel = h("select", { testid: "add-preset", onchange: (e) => { toAdd = (e.target as HTMLSelectElement).value; } },
      ...presetOptions(ctx.info, toAdd ?? undefined));
    const add = h("button", {
      class: "primary", testid: "add-variant",
      onclick: () => {
        const cur = ctx.variants();
        const preset = presetSel.value;
        ctx.change([...cur, { name: uniqueName(preset, cur.map((x) => x.name)), preset, overrides: {}, color: nextColor(cur.map((x) => x.color)) }]);
      },
    }, "Add variant");
    el.replaceChildren(
      h("h2", {}, "Variants"),
      h("div", { class: "variant-list" }, ...rows),
      h("div", { class: "variant-add" }, presetSel, add),
      ...(editing !== null && variants[editing] ? [paramForm(ctx.info, variants[editing], (overrides) => {
        const cur = ctx.variants();
        const next = cur.map((x, k) => (k === editing ? { ...x, overrides } : x));
        editing = null;
        ctx.change(next);
      }, () => { editing = null; render(); })] : []),
    );
  };

  const variantRow = (v: VariantState, i: number) => {
    const st = ctx.status(v);
    const update = (patch: Partial<VariantState>) => ctx.change(ctx.variants().map((x, k) => (k === i ? { ...x, ...patch } : x)));
    const color = h("input", { type: "color", value: v.color, testid: "variant-color", title: "colour", onchange: (e) => update({ color: (e.target as HTMLInputElement).value }) });
    const name = h("input", {
      type: "text", value: v.name, testid: "variant-name", class: "variant-name", "aria-label": "variant name",
      onchange: (e) => {
        const val = (e.target as HTMLInputElement).value.trim();
        const others = ctx.variants().filter((_, k) => k !== i).map((x) => x.name);
        if (val && !others.includes(val)) update({ name: val }); else render();
      },
    });
    const preset = h("select", {
      testid: "variant-preset",
      onchange: (e) => {
        // Keep only the overrides the new entry's schema knows (a peer has other parameters).
        const next = (e.target as HTMLSelectElement).value;
        const known = schemaOf(ctx.info, next).properties;
        update({ preset: next, overrides: Object.fromEntries(Object.entries(v.overrides).filter(([k]) => k in known)) });
      },
    }, ...presetOptions(ctx.info, v.preset));
    const nOver = Object.keys(v.overrides).length;
    const overrides = h("span", { class: "small muted", testid: "variant-overrides", title: Object.entries(v.overrides).map(([k, x]) => `${k}=${String(x)}`).join("\n") },
      nOver ? Object.entries(v.overrides).map(([k, x]) => `${k}=${String(x)}`).join(", ") : "");
    const status = h("span", { class: `variant-status ${st?.state ?? ""}`, testid: "variant-status", title: st?.message ?? "" },
      st?.state === "pending" ? "computing…" : st?.state === "error" ? `error: ${st.message}` : st?.state === "ok" ? (st.cached ? "ready (cached)" : "ready") : "");
    return h("div", { class: "variant-row", testid: "variant-row", "data-variant": v.name, style: `--variant:${v.color}` },
      color, name, preset,
      h("button", { class: "ghost", testid: "edit-params", title: "change parameters", onclick: () => { editing = editing === i ? null : i; render(); } }, nOver ? `params (${nOver})` : "params"),
      h("button", { class: "ghost", testid: "remove-variant", title: "remove", onclick: () => { editing = null; ctx.change(ctx.variants().filter((_, k) => k !== i)); } }, "✕"),
      overrides, status);
  };

  return { el, render };
}

/** A form for every parameter in the schema; submit gives the overrides that differ from the preset. */
export function paramForm(info: VariantsInfo, v: VariantState, submit: (o: Overrides) => void, cancel: () => void): HTMLElement {
  const preset: Preset | undefined = info.presets.find((p) => p.name === v.preset);
  const schema: ParamSchema = schemaOf(info, v.preset);
  const inputs: { name: string; read: () => ParamValue | undefined }[] = [];
  const fields = Object.entries(schema.properties).map(([name, prop]) => {
    const base = preset?.params[name] ?? prop.default;
    const cur = name in v.overrides ? v.overrides[name] : base;
    const tip = `${prop.description ?? ""}${base !== undefined ? `\nPreset "${v.preset}": ${String(base)}` : ""}`;
    let input: HTMLInputElement | HTMLSelectElement;
    if (prop.enum) {
      input = h("select", {}, ...prop.enum.map((o) => h("option", { value: o, selected: o === cur || undefined }, o)));
      inputs.push({ name, read: () => input.value });
    } else if (prop.type === "boolean") {
      input = h("input", { type: "checkbox", checked: cur === true });
      inputs.push({ name, read: () => (input as HTMLInputElement).checked });
    } else {
      input = h("input", { type: "number", step: "any", value: cur === undefined ? "" : String(cur) });
      inputs.push({ name, read: () => (input.value.trim() === "" ? undefined : Number(input.value)) });
    }
    input.dataset.testid = `param-${name}`;
    input.name = name;
    const changed = name in v.overrides;
    return h("label", { class: `param${changed ? " changed" : ""}`, title: tip },
      h("span", { class: "param-name" }, name), input, h("span", { class: "param-doc" }, (prop.description ?? "").split(". ")[0]));
  });
  const form = h("form", { class: "param-form", testid: "param-form" },
    h("h3", {}, `Parameters of "${v.name}" (${isPeer(preset) ? `peer estimator ${v.preset}` : `preset ${v.preset}`}; hover a name for its documentation)`),
    h("div", { class: "param-grid" }, ...fields),
    h("div", { class: "form-actions" },
      h("button", { type: "submit", class: "primary", testid: "apply-params" }, "Apply"),
      h("button", { type: "button", class: "ghost", onclick: cancel }, "Cancel"),
      h("button", { type: "button", class: "ghost", testid: "reset-params", onclick: () => submit({}) }, "Reset to preset")),
  );
  form.addEventListener("submit", (e) => {
    e.preventDefault();
    const out: Overrides = {};
    for (const { name, read } of inputs) {
      const val = read();
      const base = preset?.params[name] ?? schema.properties[name].default;
      if (val === undefined || (typeof val === "number" && Number.isNaN(val))) continue;
      if (val !== base) out[name] = val;
    }
    submit(out);
  });
  return form;
}
