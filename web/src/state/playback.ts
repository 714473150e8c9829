/**
 * The play clock: the cursor advances in log time at a chosen speed of real time, from the
 * wall clock (not by summing frame steps), so a slow frame delays the picture but never the
 * clock, and ×1 plays the log in real time.
 */
export const SPEEDS: readonly number[] = [0.1, 0.25, 0.5, 1, 2, 5, 10];
export const DEFAULT_SPEED = 1;

export function speedLabel(speed: number): string {
  return `×${speed}`;
}

/** The nearest offered speed (a permalink may carry anything). */
export function snapSpeed(speed: number): number {
  if (!Number.isFinite(speed) || speed <= 0) return DEFAULT_SPEED;
  return SPEEDS.reduce((best, s) => (Math.abs(Math.log(s / speed)) < Math.abs(Math.log(best / speed)) ? s : best), SPEEDS[0]);
}

export class PlayClock {
  private t0 = 0;
  private wall0 = 0;

  constructor(private speed: number = DEFAULT_SPEED) {}

  /** Start (or restart) at log time `t`, wall time `nowMs`. */
  start(t: number, nowMs: number): void {
    this.t0 = t;
    this.wall0 = nowMs;
  }

  /** Log time at wall time `nowMs`. */
  at(nowMs: number): number {
    return this.t0 + ((nowMs - this.wall0) / 1000) * this.speed;
  }

  /** Change speed without a jump: the clock continues from where it is now. */
  setSpeed(speed: number, nowMs: number): void {
    const t = this.at(nowMs);
    this.speed = speed;
    this.start(t, nowMs);
  }

  get rate(): number {
    return this.speed;
  }
}
