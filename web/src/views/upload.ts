/**
 * The library page: sample and public logs from the server, the user's own uploads
 * (ids in localStorage), and the upload box (drag-and-drop or file picker, transfer progress,
 * a visible parsing step, the server's message for a rejected file, and a column mapping
 * form when the server cannot detect the format).
 */
import { ApiError, type Api } from "../api/client";
import type { ColumnMapping, LogCreated, LogInfo } from "../api/types";
import { addOwnLog, ownLogs, removeOwnLog } from "../state/local-logs";
import { notify } from "../state/app";
import { fmtDuration, h } from "./dom";

export interface LibraryContext {
  api: Api;
  openLog: (log: LogInfo) => void;
}

export function mount(root: HTMLElement, ctx: LibraryContext): () => void {
  const list = h("div", { class: "library-list", testid: "library" }, h("p", { class: "muted" }, "Loading logs…"));
  const uploadBox = uploadSection(ctx, () => void refresh());
  const page = h("div", { class: "library-page" },
    h("section", { class: "card" }, h("h2", {}, "Upload a log"), uploadBox),
    h("section", { class: "card" }, h("h2", {}, "Logs"), list),
  );
  root.replaceChildren(page);

  async function refresh(): Promise<void> {
    let server: LogInfo[] = [];
    try {
      server = (await ctx.api.listLogs()).logs;
    } catch (err) {
      list.replaceChildren(h("p", { class: "error", testid: "library-error" }, `Could not list logs: ${(err as Error).message}`));
      return;
    }
    const mine: { info: LogInfo; token: string | null }[] = [];
    await Promise.all(ownLogs().map(async (own) => {
      const listed = server.find((l) => l.id === own.id);
      if (listed) { mine.push({ info: listed, token: own.delete_token }); return; }
      try {
        mine.push({ info: await ctx.api.getLog(own.id), token: own.delete_token });
      } catch (err) {
        if (err instanceof ApiError && err.status === 404) {
          removeOwnLog(own.id);
          notify(`your upload "${own.name}" is no longer on this server and was removed from the list`);
        }
      }
    }));
    const mineIds = new Set(mine.map((m) => m.info.id));
    const samples = server.filter((l) => l.sample && !mineIds.has(l.id));
    const others = server.filter((l) => !l.sample && !mineIds.has(l.id));
    list.replaceChildren(
      table("Your uploads", mine.map((m) => ({ info: m.info, kind: "yours", token: m.token })), ctx, refresh, "You have not uploaded a log from this browser yet."),
      table("Sample logs", samples.map((info) => ({ info, kind: "sample", token: null })), ctx, refresh, "No sample logs on this server."),
      ...(others.length ? [table("Public logs", others.map((info) => ({ info, kind: "public" as const, token: null })), ctx, refresh, "")] : []),
    );
  }
  void refresh();
  return () => root.replaceChildren();
}

interface Row { info: LogInfo; kind: "yours" | "sample" | "public"; token: string | null }

function table(title: string, rows: Row[], ctx: LibraryContext, refresh: () => Promise<void>, empty: string): HTMLElement {
  if (!rows.length) return h("div", { class: "lib-group" }, h("h3", {}, title), h("p", { class: "muted" }, empty));
  return h("div", { class: "lib-group" },
    h("h3", {}, title),
    h("table", { class: "lib-table" },
      h("thead", {}, h("tr", {}, ...["Name", "Duration", "Rate", "Sensors", "Truth", ""].map((c) => h("th", {}, c)))),
      h("tbody", {}, ...rows.map((r) => logRow(r, ctx, refresh))),
    ),
  );
}

function logRow(r: Row, ctx: LibraryContext, refresh: () => Promise<void>): HTMLElement {
  const l = r.info;
  const open = h("button", { class: "primary", testid: "open-log", onclick: () => ctx.openLog(l) }, "Compare");
  const del = r.kind === "yours" && r.token ? h("button", {
    class: "ghost", testid: "delete-log",
    onclick: async () => {
      if (!confirm(`Delete "${l.name}" from the server?`)) return;
      try {
        await ctx.api.deleteLog(l.id, r.token!);
        removeOwnLog(l.id);
      } catch (err) {
        notify(`Could not delete: ${(err as Error).message}`);
      }
      await refresh();
    },
  }, "Delete") : null;
  return h("tr", { testid: "log-row", "data-log-id": l.id, "data-kind": r.kind },
    h("td", {}, h("span", { class: "log-name" }, l.name), h("span", { class: "muted small" }, ` ${l.format}${l.public && r.kind === "yours" ? " · public" : ""}`),
      l.warnings?.length ? h("div", { class: "warn small" }, l.warnings.join("; ")) : null),
    h("td", { testid: "log-duration" }, fmtDuration(l.duration_s)),
    h("td", {}, `${Math.round(l.rate_hz)} Hz`),
    h("td", {}, l.sensors.join(", ")),
    h("td", { testid: "log-truth" }, l.has_truth ? "yes" : "no"),
    h("td", { class: "actions" }, open, del),
  );
}

function uploadSection(ctx: LibraryContext, onUploaded: () => void): HTMLElement {
  const input = h("input", { type: "file", testid: "file-input", accept: ".csv,.txt,.log,.ulg,.hdf5,.h5" });
  const nameIn = h("input", { type: "text", placeholder: "name (optional)", testid: "upload-name" });
  const pub = h("input", { type: "checkbox", testid: "upload-public" });
  const bar = h("progress", { max: 1, value: 0, testid: "upload-progress", hidden: true });
  const status = h("div", { class: "upload-status", testid: "upload-status", "aria-live": "polite" });
  const error = h("div", { class: "error", testid: "upload-error", hidden: true });
  const mappingHost = h("div", { testid: "mapping-host" });
  const drop = h("label", { class: "dropzone", testid: "dropzone" },
    h("strong", {}, "Drop a log file here"), h("span", {}, " or click to choose one (dizzy CSV, OpenLog, generic IMU CSV, ULog, BROAD HDF5)"), input);

  const setStatus = (text: string, kind: "info" | "ok" = "info") => { status.textContent = text; status.dataset.kind = kind; };
  const showError = (err: unknown) => {
    const msg = err instanceof ApiError ? err.describe() : (err as Error).message;
    error.hidden = false;
    error.textContent = `Rejected: ${msg}`;
  };

  async function send(file: File, mapping?: ColumnMapping): Promise<void> {
    error.hidden = true;
    mappingHost.replaceChildren();
    bar.hidden = false;
    bar.value = 0;
    setStatus(`Uploading ${file.name}…`);
    try {
      const created: LogCreated = await ctx.api.uploadLog(file, {
        name: nameIn.value.trim() || undefined, public: pub.checked, mapping,
        onProgress: (f) => { bar.value = f; setStatus(`Uploading ${file.name}… ${Math.round(f * 100)} %`); },
        onSent: () => { bar.removeAttribute("value"); setStatus(`Parsing ${file.name} on the server…`); },
      });
      addOwnLog({ id: created.id, name: created.name, delete_token: created.delete_token, added_at: new Date().toISOString() });
      bar.hidden = true;
      setStatus(`Stored "${created.name}": ${created.n_samples} samples, ${fmtDuration(created.duration_s)} at ${Math.round(created.rate_hz)} Hz (${created.format}).` +
        (created.warnings.length ? ` Warnings: ${created.warnings.join("; ")}` : ""), "ok");
      onUploaded();
    } catch (err) {
      bar.hidden = true;
      setStatus("");
      showError(err);
      if (err instanceof ApiError && err.unknownFormat) {
        const columns = await headerColumns(file);
        if (columns.length) mappingHost.replaceChildren(mappingForm(columns, (m) => void send(file, m)));
      }
    }
  }

  input.addEventListener("change", () => { const f = input.files?.[0]; if (f) void send(f); input.value = ""; });
  drop.addEventListener("dragover", (e) => { e.preventDefault(); drop.classList.add("over"); });
  drop.addEventListener("dragleave", () => drop.classList.remove("over"));
  drop.addEventListener("drop", (e) => {
    e.preventDefault();
    drop.classList.remove("over");
    const f = e.dataTransfer?.files?.[0];
    if (f) void send(f);
  });

  return h("div", { class: "upload" },
    drop,
    h("div", { class: "upload-opts" }, nameIn, h("label", {}, pub, " list publicly")),
    bar, status, error, mappingHost);
}

/** The header row of a text table (first non-comment line), split on its separator. */
export async function headerColumns(file: File): Promise<string[]> {
  const text = await file.slice(0, 65536).text();
  return splitHeader(text);
}

export function splitHeader(text: string): string[] {
  const line = text.split(/\r?\n/).find((l) => l.trim() && !l.startsWith("#")) ?? "";
  const sep = [",", ";", "\t"].reduce((best, s) => (line.split(s).length > line.split(best).length ? s : best), ",");
  return line.split(sep).map((c) => c.trim().replace(/^"|"$/g, "")).filter(Boolean).slice(0, 200);
}

const FRAMES: [string, string][] = [
  ["udb", "udb: x left wing, y nose, z down (MatrixPilot)"],
  ["frd", "frd / ned: x forward, y right, z down (PX4)"],
  ["flu", "flu / nwu: x forward, y left, z up (ROS, x-io)"],
  ["rfu", "rfu / enu: x right, y forward, z up (Android)"],
];

/** Guess the column for a role from its name (t, gyro x, ...). */
export function guessColumn(columns: string[], role: string, axis = ""): string {
  const norm = (c: string) => c.toLowerCase().replace(/[^a-z0-9]/g, "");
  const pats: Record<string, RegExp[]> = {
    t: [/^t$/, /^time/, /timestamp/],
    gyro: [new RegExp(`^(g|gyr|gyro|gyroscope|w|omega)${axis}`), new RegExp(`gyr.*${axis}`)],
    accel: [new RegExp(`^(a|acc|accel|accelerometer)${axis}`), new RegExp(`acc.*${axis}`)],
    mag: [new RegExp(`^(m|mag|magnetometer)${axis}`), new RegExp(`mag.*${axis}`)],
  };
  for (const re of pats[role] ?? []) {
    const hit = columns.find((c) => re.test(norm(c)));
    if (hit) return hit;
  }
  return "";
}

export function mappingForm(columns: string[], submit: (m: ColumnMapping) => void): HTMLElement {
  const sel = (testid: string, value: string, optional = false) =>
    h("select", { testid }, optional ? h("option", { value: "" }, "(none)") : null,
      ...columns.map((c) => h("option", { value: c, selected: c === value || undefined }, c)));
  const unitSel = (testid: string, units: string[]) => h("select", { testid }, ...units.map((u) => h("option", { value: u }, u)));
  const t = sel("map-t", guessColumn(columns, "t"));
  const tUnit = unitSel("map-t-unit", ["s", "ms", "us", "ns"]);
  const gyro = ["x", "y", "z"].map((a) => sel(`map-gyro-${a}`, guessColumn(columns, "gyro", a)));
  const gyroUnit = unitSel("map-gyro-unit", ["rad/s", "deg/s"]);
  const accel = ["x", "y", "z"].map((a) => sel(`map-accel-${a}`, guessColumn(columns, "accel", a)));
  const accelUnit = unitSel("map-accel-unit", ["g", "m/s^2"]);
  const mag = ["x", "y", "z"].map((a) => sel(`map-mag-${a}`, guessColumn(columns, "mag", a), true));
  const frame = h("select", { testid: "map-frame" }, ...FRAMES.map(([v, label]) => h("option", { value: v }, label)));
  const form = h("form", { class: "mapping-form card-inner", testid: "mapping-form" },
    h("p", {}, "The server could not tell what this table holds. Say which columns are which, then send it again:"),
    h("div", { class: "map-grid" },
      h("label", {}, "time"), t, tUnit, h("span", {}),
      h("label", {}, "gyro x y z"), ...gyro, gyroUnit,
      h("label", {}, "accel x y z"), ...accel, accelUnit,
      h("label", {}, "mag x y z"), ...mag, h("span", { class: "muted small" }, "optional"),
      h("label", {}, "sensor frame"), frame,
    ),
    h("button", { type: "submit", class: "primary", testid: "map-submit" }, "Upload with this mapping"),
  );
  form.addEventListener("submit", (e) => {
    e.preventDefault();
    const m: ColumnMapping = {
      t: t.value, t_unit: tUnit.value as ColumnMapping["t_unit"],
      gyro: gyro.map((s) => s.value) as [string, string, string], gyro_unit: gyroUnit.value as ColumnMapping["gyro_unit"],
      accel: accel.map((s) => s.value) as [string, string, string], accel_unit: accelUnit.value as ColumnMapping["accel_unit"],
      frame: frame.value,
    };
    if (mag.every((s) => s.value)) m.mag = mag.map((s) => s.value) as [string, string, string];
    submit(m);
  });
  return form;
}
