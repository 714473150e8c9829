import { describe, expect, it } from "vitest";
import { latestSender } from "./latest";

/** A hand-driven frame clock and requests that settle when the test says so. */
function harness() {
  const frames: (() => void)[] = [];
  const requests: { value: number; resolve: () => void; reject: (e: unknown) => void }[] = [];
  const s = latestSender<number>(
    (value) => new Promise<void>((resolve, reject) => requests.push({ value, resolve, reject })),
    { frame: (fn) => frames.push(fn), now: () => 0 },
  );
  const tick = async () => {
    const due = frames.splice(0);
    for (const fn of due) fn();
    await Promise.resolve();
  };
  const settle = async (i: number, ok = true) => {
    if (ok) requests[i].resolve(); else requests[i].reject(new Error("boom"));
    for (let k = 0; k < 5; k++) await Promise.resolve();
  };
  return { s, frames, requests, tick, settle };
}

describe("latestSender", () => {
  it("sends at most once per frame, the latest value", async () => {
    const { s, requests, tick } = harness();
    for (let i = 0; i < 100; i++) s.push(i);
    expect(requests).toHaveLength(0); // nothing before the frame
    await tick();
    expect(requests.map((r) => r.value)).toEqual([99]);
    expect(s.stats()).toMatchObject({ pushed: 100, sent: 1, inFlight: true });
  });

  it("keeps one request in flight; values meanwhile collapse into the newest", async () => {
    const { s, requests, tick, settle, frames } = harness();
    s.push(1);
    await tick();
    for (let i = 2; i <= 50; i++) { s.push(i); await tick(); }
    expect(requests.map((r) => r.value)).toEqual([1]); // still in flight: nothing else went out
    expect(frames).toHaveLength(0);
    await settle(0);
    await tick();
    expect(requests.map((r) => r.value)).toEqual([1, 50]);
    await settle(1);
    await tick();
    expect(requests).toHaveLength(2); // nothing pending: no request
    expect(s.stats().inFlight).toBe(false);
  });

  it("carries on after a failed request and reports it", async () => {
    const { s, requests, tick, settle } = harness();
    s.push(1);
    await tick();
    s.push(2);
    await settle(0, false);
    await tick();
    expect(requests.map((r) => r.value)).toEqual([1, 2]);
    expect(s.stats().failed).toBe(1);
  });

  it("idle() resolves once nothing is pending or in flight", async () => {
    const { s, tick, settle } = harness();
    let done = false;
    s.push(1);
    const idle = s.idle().then(() => { done = true; });
    await tick();
    expect(done).toBe(false);
    await settle(0);
    await idle;
    expect(done).toBe(true);
  });

  it("cancel() drops what is pending", async () => {
    const { s, requests, tick } = harness();
    s.push(1);
    s.cancel();
    s.push(2);
    await tick();
    expect(requests).toHaveLength(0);
  });
});
