import { describe, expect, it } from "vitest";
import { PlayClock, SPEEDS, snapSpeed } from "./playback";

describe("PlayClock", () => {
  it("×1 is real time, from the wall clock", () => {
    const c = new PlayClock(1);
    c.start(10, 5000);
    expect(c.at(5000)).toBe(10);
    expect(c.at(6500)).toBeCloseTo(11.5);
  });

  it("scales by the speed and changes speed without a jump", () => {
    const c = new PlayClock(0.25);
    c.start(0, 0);
    expect(c.at(4000)).toBeCloseTo(1);
    c.setSpeed(10, 4000);
    expect(c.at(4000)).toBeCloseTo(1);
    expect(c.at(4100)).toBeCloseTo(2);
    expect(c.rate).toBe(10);
  });

  it("offers the toolbar's speeds and snaps others to the nearest", () => {
    expect(SPEEDS).toEqual([0.1, 0.25, 0.5, 1, 2, 5, 10]);
    expect(snapSpeed(0.3)).toBe(0.25);
    expect(snapSpeed(7)).toBe(5);
    expect(snapSpeed(-1)).toBe(1);
    expect(snapSpeed(Number.NaN)).toBe(1);
    expect(snapSpeed(100)).toBe(10);
  });
});
