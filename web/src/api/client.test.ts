import { describe, expect, it } from "vitest";
import { Api, ApiError, appBase, errorFromBody, seriesQuery } from "./client";

function fakeFetch(status: number, body: unknown, seen: { url?: string; init?: RequestInit } = {}) {
  return async (url: string, init?: RequestInit) => {
    seen.url = url;
    seen.init = init;
    const text = typeof body === "string" ? body : JSON.stringify(body);
    return new Response(status === 204 ? null : text, { status, headers: { "Content-Type": "application/json" } });
  };
}

describe("api wrapper", () => {
  it("returns the JSON of a 2xx", async () => {
    const api = new Api("", fakeFetch(200, { status: "ok", version: "1.2" }));
    await expect(api.health()).resolves.toEqual({ status: "ok", version: "1.2" });
  });

  it("turns a 4xx body into a typed ApiError", async () => {
    const api = new Api("", fakeFetch(422, { detail: "kp_rp must be >= 0, got -1.0", field: "kp_rp", line: null, column: null }));
    const err = await api.createRun({ log_id: "x", variant: { preset: "baseline", overrides: { kp_rp: -1 } } }).catch((e: unknown) => e);
    expect(err).toBeInstanceOf(ApiError);
    const e = err as ApiError;
    expect(e.status).toBe(422);
    expect(e.field).toBe("kp_rp");
    expect(e.detail).toContain("kp_rp must be");
    expect(e.unknownFormat).toBe(false);
  });

  it("keeps line and column for a broken file", async () => {
    const e = await errorFromBody(422, JSON.stringify({ detail: "t must strictly increase", line: 12, column: "t" }));
    expect(e.line).toBe(12);
    expect(e.column).toBe("t");
    expect(e.describe()).toBe("t must strictly increase (line 12, column t)");
  });

  it("recognises the unknown-format message", async () => {
    const e = await errorFromBody(415, JSON.stringify({ detail: "unrecognised log format: tried extension '.csv'" }));
    expect(e.unknownFormat).toBe(true);
  });

  it("flattens FastAPI validation lists and names the field", async () => {
    const e = await errorFromBody(422, JSON.stringify({ detail: [{ loc: ["body", "variant", "kp_rpp"], msg: "extra inputs are not permitted" }] }));
    expect(e.detail).toBe("variant.kp_rpp: extra inputs are not permitted");
    expect(e.field).toBe("kp_rpp");
  });

  it("copes with a non-JSON error body (e.g. a proxy's 413)", async () => {
    const e = await errorFromBody(413, "<html>Request Entity Too Large</html>");
    expect(e.status).toBe(413);
    expect(e.detail).toContain("Too Large");
  });

  it("sends JSON bodies and the delete token", async () => {
    const seen: { url?: string; init?: RequestInit } = {};
    await new Api("", fakeFetch(204, "", seen)).deleteLog("a b", "tok");
    expect(seen.url).toBe("/api/logs/a%20b");
    expect((seen.init?.headers as Record<string, string>)["X-Delete-Token"]).toBe("tok");
    await new Api("", fakeFetch(201, { slug: "s", url: "/s/s" }, seen)).createView({ a: 1 });
    expect(seen.init?.body).toBe(JSON.stringify({ state: { a: 1 } }));
  });

  it("reports an unreachable server as ApiError status 0", async () => {
    const api = new Api("", async () => { throw new TypeError("Failed to fetch"); });
    const e = (await api.variants().catch((x: unknown) => x)) as ApiError;
    expect(e.status).toBe(0);
    expect(e.detail).toContain("cannot reach");
  });

  it("builds series queries", () => {
    expect(seriesQuery({ names: ["r6", "r7"], t0: 1, t1: 2.5, maxPoints: 1200.4 })).toBe("names=r6%2Cr7&t0=1&t1=2.5&max_points=1200");
    expect(seriesQuery({ names: ["gx"], t0: NaN })).toBe("names=gx");
  });
});

describe("appBase", () => {
  it("is the root the page is served under, for / and /s/{slug}, with or without a proxy prefix", () => {
    expect(appBase("/")).toBe("");
    expect(appBase("/s/abc123")).toBe("");
    expect(appBase("/dizzy/")).toBe("/dizzy");
    expect(appBase("/dizzy/s/abc123")).toBe("/dizzy");
    expect(appBase("/dizzy/index.html")).toBe("/dizzy");
  });
});
