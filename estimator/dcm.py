"""The compiled per-sample DCM loop (DESIGN.md, "The estimator", steps 1-8) and nothing else.

Scalar loops for numba; every array is passed in, nothing is allocated per sample. The
readable oracle this kernel is held to is ``estimator.reference``. Layout of the inputs and of
``out`` is defined in ``estimator.setup`` (``CONST_*``, ``FLAG_*``, ``MISC_*``, ``OUT_NAMES``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Column indices of ``out`` (rows of the (N_OUT, N) array); see setup.OUT_NAMES.
O_R, O_WI, O_WP, O_GAIN, O_SPIN, O_BOOST, O_ERP, O_EYAW = 0, 9, 12, 15, 18, 19, 20, 23

# FMA contraction and re-association shorten the loop's dependency chain (it is latency-bound);
# no "nnan"/"ninf": NaN and Inf keep their IEEE meaning. Results match the reference to ~1e-12.
FASTMATH = {"contract", "reassoc", "nsz", "arcp"}


@njit(cache=True, nogil=True, fastmath=FASTMATH)
def _lagged_attitude(hist_t, hist_R, head, count, tau, Rm):  # pragma: no cover - numba
    """Fill Rm[0:6] with rows X and Y of the attitude at time ``tau`` (all the heading error
    needs), linearly interpolated in the ring.

    The ring holds ``count`` entries, oldest at ``head - count + 1``; a binary search over
    their age finds the last entry at or before ``tau`` (O(log n) even at 1 kHz with mag
    readings on every sample).
    """
    m = hist_t.shape[0]
    oldest = head - count + 1
    lo, hi = 0, count - 1  # indices by age; find the last i with t(i) <= tau
    if hist_t[oldest % m] > tau:
        for q in range(6):  # older than the history: the oldest attitude known
            Rm[q] = hist_R[oldest % m, q]
        return
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if hist_t[(oldest + mid) % m] <= tau:
            lo = mid
        else:
            hi = mid - 1
    j0 = (oldest + lo) % m
    if lo == count - 1:
        for q in range(6):
            Rm[q] = hist_R[j0, q]
        return
    j1 = (oldest + lo + 1) % m
    t_lo, t_hi = hist_t[j0], hist_t[j1]
    w = (tau - t_lo) / (t_hi - t_lo) if t_hi > t_lo else 1.0
    for q in range(6):
        Rm[q] = hist_R[j0, q] + w * (hist_R[j1, q] - hist_R[j0, q])


@njit(cache=True, nogil=True, fastmath=FASTMATH)
def dcm_kernel(  # noqa: C901 - the per-sample loop is one unit on purpose
    t, gyro, accel, mag, mag_new, consts, flags, R, w_i, w_p, gain, e_yaw, misc, hist_t, hist_R, out
):  # pragma: no cover - numba
    """Run the DCM over samples ``0..N-1``, updating the state arrays in place.

    Args:
        t: (N,) s. gyro: (N, 3) rad/s. accel: (N, 3) g (specific force). mag: (N, 3) any unit.
        mag_new: (N,) uint8, 1 where ``mag`` holds a new reading.
        consts, flags: see ``estimator.setup``.
        R: (9,) row-major body->earth; w_i, w_p, gain, e_yaw: (3,); misc: (4,) see setup.
        hist_t: (M,), hist_R: (M, 6): ring buffer of past attitudes (rows X and Y, what the
            heading error reads) for latency compensation.
        out: (26, N) per-sample outputs, rows as in ``setup.OUT_NAMES``.
    """
    kp_rp, ki_rp, kp_yaw, ki_yaw = consts[0], consts[1], consts[2], consts[3]
    cutoff, boost_lo, boost_hi = consts[4], consts[5], consts[6]
    inv_tau, cal_min, clamp, latency = consts[7], consts[8], consts[9], consts[10]
    north_x, north_y = consts[11], consts[12]
    dizzy_proof, gain_boost, autocal, update, mag_comp = (
        flags[0],
        flags[1],
        flags[2],
        flags[3],
        flags[4],
    )
    t_prev, started = misc[0], misc[1]
    head, count = int(misc[2]), int(misc[3])
    m_hist = hist_t.shape[0]
    Rm = np.empty(9)
    rad2deg = 180.0 / math.pi
    lo, hi = 1.0 - clamp, 1.0 + clamp
    # The state lives in scalars during the loop (registers, not memory: the loop is
    # latency-bound on the chain R -> error -> feedback -> R) and goes back to the arrays after.
    r0, r1, r2, r3, r4, r5, r6, r7, r8 = R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8]
    wi0, wi1, wi2 = w_i[0], w_i[1], w_i[2]
    wp0, wp1, wp2 = w_p[0], w_p[1], w_p[2]
    g0, g1, g2 = gain[0], gain[1], gain[2]
    ey0, ey1, ey2 = e_yaw[0], e_yaw[1], e_yaw[2]
    for k in range(t.shape[0]):
        gx, gy, gz = gyro[k, 0], gyro[k, 1], gyro[k, 2]
        # 1. spin: the raw gyro magnitude
        spin = math.sqrt(gx * gx + gy * gy + gz * gz)
        dt = t[k] - t_prev if started != 0.0 else 0.0
        # 2. corrected rate, 3. rotation update
        tx = (g0 * gx + wi0) * dt + wp0 * dt
        ty = (g1 * gy + wi1) * dt + wp1 * dt
        tz = (g2 * gz + wi2) * dt + wp2 * dt
        if update == 2:  # exact: R <- R exp([θ]x) (Rodrigues), M = I + a K + b K², K = [θ]x
            th2 = tx * tx + ty * ty + tz * tz
            if th2 < 0.09:  # |θ| < 0.3 rad: Taylor series, error < 2e-13
                a = 1.0 - th2 / 6.0 * (1.0 - th2 / 20.0 * (1.0 - th2 / 42.0 * (1.0 - th2 / 72.0)))
                b = 0.5 * (
                    1.0 - th2 / 12.0 * (1.0 - th2 / 30.0 * (1.0 - th2 / 56.0 * (1.0 - th2 / 90.0)))
                )
            else:
                th = math.sqrt(th2)
                a = math.sin(th) / th
                b = (1.0 - math.cos(th)) / th2
            m00 = 1.0 - b * (ty * ty + tz * tz)
            m11 = 1.0 - b * (tx * tx + tz * tz)
            m22 = 1.0 - b * (tx * tx + ty * ty)
            m01 = -a * tz + b * tx * ty
            m10 = a * tz + b * tx * ty
            m02 = a * ty + b * tx * tz
            m20 = -a * ty + b * tx * tz
            m12 = -a * tx + b * ty * tz
            m21 = a * tx + b * ty * tz
            x0 = r0 * m00 + r1 * m10 + r2 * m20
            x1 = r0 * m01 + r1 * m11 + r2 * m21
            x2 = r0 * m02 + r1 * m12 + r2 * m22
            y0 = r3 * m00 + r4 * m10 + r5 * m20
            y1 = r3 * m01 + r4 * m11 + r5 * m21
            y2 = r3 * m02 + r4 * m12 + r5 * m22
        else:
            if update == 1:  # tan boost: θ(1 + |θ|²/3)
                s = 1.0 + (tx * tx + ty * ty + tz * tz) * (1.0 / 3.0)
                tx *= s
                ty *= s
                tz *= s
            # rows times (I + [θ]x): r + r x θ
            x0 = r0 + (r1 * tz - r2 * ty)
            x1 = r1 + (r2 * tx - r0 * tz)
            x2 = r2 + (r0 * ty - r1 * tx)
            y0 = r3 + (r4 * tz - r5 * ty)
            y1 = r4 + (r5 * tx - r3 * tz)
            y2 = r5 + (r3 * ty - r4 * tx)
        # 4. renormalize (paper eq. 18-21): only rows X and Y are needed, Z = X x Y
        e = 0.5 * (x0 * y0 + x1 * y1 + x2 * y2)
        ax0, ax1, ax2 = x0 - e * y0, x1 - e * y1, x2 - e * y2
        ay0, ay1, ay2 = y0 - e * x0, y1 - e * x1, y2 - e * x2
        az0 = ax1 * ay2 - ax2 * ay1
        az1 = ax2 * ay0 - ax0 * ay2
        az2 = ax0 * ay1 - ax1 * ay0
        sx = 0.5 * (3.0 - (ax0 * ax0 + ax1 * ax1 + ax2 * ax2))
        sy = 0.5 * (3.0 - (ay0 * ay0 + ay1 * ay1 + ay2 * ay2))
        sz = 0.5 * (3.0 - (az0 * az0 + az1 * az1 + az2 * az2))
        r0, r1, r2 = ax0 * sx, ax1 * sx, ax2 * sx
        r3, r4, r5 = ay0 * sy, ay1 * sy, ay2 * sy
        r6, r7, r8 = az0 * sz, az1 * sz, az2 * sz
        if mag_comp != 0:
            head += 1
            if head == m_hist:
                head = 0
            if count < m_hist:
                count += 1
            hist_t[head] = t[k]
            hist_R[head, 0], hist_R[head, 1], hist_R[head, 2] = r0, r1, r2
            hist_R[head, 3], hist_R[head, 4], hist_R[head, 5] = r3, r4, r5
        # 5. roll-pitch error: g_b x R[2,:], g_b = -accel (g); R[2,:] = sz·az, so the
        #    cross product with az runs beside sz (shorter chain), scaled after
        bx, by, bz = -accel[k, 0], -accel[k, 1], -accel[k, 2]
        erx = (by * az2 - bz * az1) * sz
        ery = (bz * az0 - bx * az2) * sz
        erz = (bx * az1 - by * az0) * sz
        # 6. yaw error from the magnetometer, at each new reading, held in between
        if mag_new[k] != 0:
            mx, my, mz = mag[k, 0], mag[k, 1], mag[k, 2]
            if mag_comp != 0:
                _lagged_attitude(hist_t, hist_R, head, count, t[k] - latency, Rm)
            else:
                Rm[0], Rm[1], Rm[2], Rm[3], Rm[4], Rm[5] = r0, r1, r2, r3, r4, r5
            bex = Rm[0] * mx + Rm[1] * my + Rm[2] * mz
            bey = Rm[3] * mx + Rm[4] * my + Rm[5] * mz
            hn = math.sqrt(bex * bex + bey * bey)
            if hn > 0.0:
                e_h = (bex * north_y - bey * north_x) / hn
                ey0, ey1, ey2 = e_h * r6, e_h * r7, e_h * r8
        # 7. PI feedback with the optional spin boost and dizzy-proof integrator freeze
        f = 1.0
        if gain_boost != 0 and spin > boost_lo:
            f = (spin if spin < boost_hi else boost_hi) / boost_lo
        fk, fky = f * kp_rp, f * kp_yaw
        wp0 = fk * erx + fky * ey0
        wp1 = fk * ery + fky * ey1
        wp2 = fk * erz + fky * ey2
        if not (dizzy_proof != 0 and spin >= cutoff):
            ki, kiy = dt * ki_rp, dt * ki_yaw
            wi0 += ki * erx + kiy * ey0
            wi1 += ki * ery + kiy * ey1
            wi2 += ki * erz + kiy * ey2
        # 8. gyro gain calibration
        if autocal != 0 and spin > cal_min:
            c = dt * inv_tau / (spin * spin)
            g0 = min(max(g0 + c * gx * wp0, lo), hi)
            g1 = min(max(g1 + c * gy * wp1, lo), hi)
            g2 = min(max(g2 + c * gz * wp2, lo), hi)
        out[0, k], out[1, k], out[2, k] = r0, r1, r2
        out[3, k], out[4, k], out[5, k] = r3, r4, r5
        out[6, k], out[7, k], out[8, k] = r6, r7, r8
        out[9, k], out[10, k], out[11, k] = wi0, wi1, wi2
        out[12, k], out[13, k], out[14, k] = wp0, wp1, wp2
        out[15, k], out[16, k], out[17, k] = g0, g1, g2
        out[18, k] = spin * rad2deg
        out[19, k] = f
        out[20, k], out[21, k], out[22, k] = erx, ery, erz
        out[23, k], out[24, k], out[25, k] = ey0, ey1, ey2
        t_prev = t[k]
        started = 1.0
    R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8] = r0, r1, r2, r3, r4, r5, r6, r7, r8
    w_i[0], w_i[1], w_i[2] = wi0, wi1, wi2
    w_p[0], w_p[1], w_p[2] = wp0, wp1, wp2
    gain[0], gain[1], gain[2] = g0, g1, g2
    e_yaw[0], e_yaw[1], e_yaw[2] = ey0, ey1, ey2
    misc[0], misc[1], misc[2], misc[3] = t_prev, started, float(head), float(count)
