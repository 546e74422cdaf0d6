/**
 * Pure helpers of the viewer's input: the pointer's recent motion, the release
 * of a drag (complete the turn or fall back, from where the corner is and how
 * fast it moved), and a per-second rate of events for `stats`.
 *
 * Coordinates are the turn's model frame (metres, the held page's spine at
 * x = 0, its free edge at x = W; the page turns towards −x).
 */

/** How far back the release velocity looks, ms: a flick is the last tenth of a second. */
export const FLICK_WINDOW_MS = 100;
/** A release faster than this, in page widths per second, is a flick. */
export const FLICK_SPEED = 3;

/** Keeps the last moments of the pointer's motion: [{ t (ms), x, y }], newest last. */
export class MotionTrail {
  constructor(windowMs = FLICK_WINDOW_MS) {
    this.windowMs = windowMs;
    this.samples = [];
  }

  add(t, x, y) {
    this.samples.push({ t, x, y });
    // Keep one sample older than the window, so a velocity spans all of it.
    while (this.samples.length > 2 && this.samples[1].t < t - this.windowMs) this.samples.shift();
  }

  clear() {
    this.samples = [];
  }

  /**
   * The velocity over the window ending at @p now, m/s: from the oldest sample
   * in the window (or the one just before it) to the newest. A pointer that has
   * rested for longer than the window has no velocity.
   */
  velocity(now) {
    const s = this.samples;
    if (s.length < 2) return { x: 0, y: 0 };
    const last = s[s.length - 1];
    if (now - last.t > this.windowMs) return { x: 0, y: 0 };
    const first = s[0];
    const dt = (last.t - first.t) / 1000;
    if (!(dt > 0)) return { x: 0, y: 0 };
    return { x: (last.x - first.x) / dt, y: (last.y - first.y) / dt };
  }
}

/**
 * What a released drag does. @p cornerX: the held corner's x (model frame, m)
 * where it was let go; @p vx: its release velocity along x (m/s); @p width: W.
 * Past the spine (x < 0) the turn completes, short of it the page falls back,
 * unless the release was a flick: towards the spine it completes, away from it
 * it falls back. @return { complete, speed }: speed ≥ 1 scales the animation
 * that finishes the turn so that it carries on at about the release's pace.
 */
export function releaseTurn(cornerX, vx, width) {
  const pace = Math.abs(vx) / width; // page widths per second
  let complete = cornerX < 0;
  if (pace >= FLICK_SPEED) complete = vx < 0;
  const speed = pace >= FLICK_SPEED ? Math.min(3, pace / FLICK_SPEED) : 1;
  return { complete, speed };
}

/** Counts events and reports their rate over the last second. */
export class RateMeter {
  constructor(windowMs = 1000) {
    this.windowMs = windowMs;
    this.times = [];
  }

  tick(now) {
    this.times.push(now);
    this.#trim(now);
  }

  /** Events per second over the window ending at @p now. */
  perSecond(now) {
    this.#trim(now);
    return (this.times.length * 1000) / this.windowMs;
  }

  #trim(now) {
    let k = 0;
    while (k < this.times.length && this.times[k] <= now - this.windowMs) ++k;
    if (k) this.times.splice(0, k);
  }
}

/** Two taps within this many ms … */
export const DOUBLE_TAP_MS = 300;
/** … and this many CSS px of each other are a double tap. */
export const DOUBLE_TAP_PX = 30;

/**
 * Tells a double tap from single taps. tap(t, x, y) says 'double' when the
 * previous tap was within DOUBLE_TAP_MS and DOUBLE_TAP_PX of this one (the pair
 * is then used up: a third tap starts a new pair), else 'single'. forget()
 * drops the previous tap (after a drag, or a single tap that acted at once).
 */
export class TapTracker {
  constructor(ms = DOUBLE_TAP_MS, px = DOUBLE_TAP_PX) {
    this.ms = ms;
    this.px = px;
    this.last = null;
  }

  tap(t, x, y) {
    const l = this.last;
    if (l && t - l.t <= this.ms && t >= l.t && Math.hypot(x - l.x, y - l.y) <= this.px) {
      this.last = null;
      return 'double';
    }
    this.last = { t, x, y };
    return 'single';
  }

  forget() {
    this.last = null;
  }
}
