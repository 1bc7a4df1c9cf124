#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""The accuracy methods of METHODS.md written again in numpy/scipy, from the page alone.

Two uses (bench/reference_day.sh runs both):
  * a speed reference: the same work as `staracc analyze --db DB --json` over a whole
    stored interval, done the way an analyst would write it in numpy/scipy;
  * a second implementation: its figures are compared with StarAcc's, so that the two
    readings of METHODS.md agree (or the difference is seen).

It reads the store's tables directly (SQLite; docs/store.md) and prints one JSON
object shaped like the `analyze --json` keys it computes. Written for PuJiang-1's
dictionary: units APS (A) and CCD (B), a 2 s period, W = 80, tracking mode 2, nominal
angle 25.91 deg.

    python3 bench/reference/methods_reference.py DB [--unit-a APS --unit-b CCD]
"""
import argparse
import json
import sqlite3
import sys

import numpy as np
from numpy.polynomial import legendre
from scipy.interpolate import CubicSpline
from scipy.signal import welch

ARCSEC_PER_RAD = 180.0 / np.pi * 3600.0
PERIOD_S = 2.0
WINDOW = 80
DEGREE = 7
NORM_TOLERANCE = 1e-3
TRACKING_MODE = 2
NOMINAL_DEG = 25.91
STAR_BINS = [(3, 5), (6, 8), (9, 11), (12, 14), (15, 10**9)]


# --- §1 conventions ------------------------------------------------------------------

def attitude_matrix(q):
    """A(q) of METHODS §1 for an (n, 4) array, scalar first: (n, 3, 3)."""
    q0, q1, q2, q3 = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    a = np.empty((len(q), 3, 3))
    a[:, 0, 0] = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
    a[:, 0, 1] = 2 * (q1 * q2 + q0 * q3)
    a[:, 0, 2] = 2 * (q1 * q3 - q0 * q2)
    a[:, 1, 0] = 2 * (q1 * q2 - q0 * q3)
    a[:, 1, 1] = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    a[:, 1, 2] = 2 * (q2 * q3 + q0 * q1)
    a[:, 2, 0] = 2 * (q1 * q3 + q0 * q2)
    a[:, 2, 1] = 2 * (q2 * q3 - q0 * q1)
    a[:, 2, 2] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    return a


def angles_arcsec(q):
    """θx, θy, θz of §1 for small rotations q, (n, 3) in arcseconds."""
    a = attitude_matrix(q)
    tx = np.arcsin(np.clip(a[:, 1, 2], -1, 1))
    ty = np.arctan2(-a[:, 0, 2], a[:, 2, 2])
    tz = np.arctan2(-a[:, 1, 0], a[:, 1, 1])
    return np.column_stack([tx, ty, tz]) * ARCSEC_PER_RAD


def hamilton(p, q):
    """p ⊗ q for (n, 4) arrays."""
    p0, p1, p2, p3 = p.T
    q0, q1, q2, q3 = q.T
    return np.column_stack([
        p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3,
        p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
        p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1,
        p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0,
    ])


def conjugate(q):
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def normalised(q):
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def three_sigma(values):
    """3σ per column, mean removed, divisor N − 1 (§1)."""
    return 3.0 * np.std(values, axis=0, ddof=1)


def prepare(t, q, valid, mode, gap_factor):
    """§1 preparation: the kept samples, split into segments at gaps (a list of (t, q))."""
    order = np.argsort(t, kind="stable")
    t, q, valid, mode = t[order], q[order], valid[order], mode[order]
    norm = np.linalg.norm(q, axis=1)
    keep = (valid == 1) & (mode == TRACKING_MODE) & np.isfinite(norm) & np.isfinite(t) \
        & (np.abs(norm - 1.0) <= NORM_TOLERANCE)
    t, q = t[keep], normalised(q[keep])
    first = np.concatenate([[True], np.diff(t) != 0])  # drop exact duplicate times
    t, q = t[first], q[first]
    cuts = np.flatnonzero(np.diff(t) > gap_factor * PERIOD_S) + 1
    segments = []
    for ts, qs in zip(np.split(t, cuts), np.split(q, cuts)):
        if len(ts) == 0:
            continue
        # Signs continuous: negate q_i where q_i · q_{i−1} < 0, cumulatively.
        flips = np.concatenate([[1.0], np.sign(np.einsum("ij,ij->i", qs[1:], qs[:-1]))])
        flips[flips == 0] = 1.0
        segments.append((ts, qs * np.cumprod(flips)[:, None]))
    return segments


def spline(ts, qs):
    """The §2 natural cubic spline of each component; its values are normalised."""
    s = CubicSpline(ts, qs, bc_type="natural", axis=0)
    return lambda t: normalised(s(t))


def grid(ts):
    """The §2 grid t_k = t_first + k·T, every t_k ≤ t_last."""
    tk = ts[0] + np.arange(int(np.floor((ts[-1] - ts[0]) / PERIOD_S)) + 2) * PERIOD_S
    return tk[tk <= ts[-1]]


# --- §2 NEA ----------------------------------------------------------------------------

def nea(segments):
    increments, detrended, times = [], [], []
    for ts, qs in segments:
        if len(ts) < 10:
            continue
        tk = grid(ts)
        qk = spline(ts, qs)(tk)
        inc = angles_arcsec(hamilton(conjugate(qk[1:]), qk[:-1]))  # eq. 2
        inc -= inc.mean(axis=0)  # step 5
        increments.append(inc)
        times.append(tk[:-1])
        m = len(inc)
        if m <= WINDOW:  # step 8: the segment mean
            detrended.append(inc)
            continue
        s = np.clip(np.arange(m) - WINDOW // 2, 0, m - WINDOW)
        csum = np.vstack([np.zeros(3), np.cumsum(inc, axis=0)])
        detrended.append(inc - (csum[s + WINDOW] - csum[s]) / WINDOW)
    if not increments:
        return None
    inc = np.vstack(increments)
    n = three_sigma(inc)
    return {"nea": n, "nea_white": n / np.sqrt(2), "nea_detrended": three_sigma(np.vstack(detrended)),
            "increments": inc, "increment_times": np.concatenate(times)}


# --- §3 total error ------------------------------------------------------------------

def sliding_window_residuals(segments):
    out = []
    for ts, qs in segments:
        n = len(ts)
        if n < WINDOW:
            continue
        for i in range(n):
            s = min(max(i - WINDOW // 2, 0), n - WINDOW)
            tw, qw = ts[s:s + WINDOW], qs[s:s + WINDOW]
            mid, h = 0.5 * (tw[0] + tw[-1]), 0.5 * (tw[-1] - tw[0])
            basis = legendre.legvander((tw - mid) / h, DEGREE)
            coef, *_ = np.linalg.lstsq(basis, qw, rcond=None)
            ref = legendre.legvander(np.array([(ts[i] - mid) / h]), DEGREE) @ coef
            out.append(hamilton(conjugate(normalised(ref)), qs[i:i + 1])[0])
    return angles_arcsec(np.array(out)) if out else None


# --- §6 star counts ------------------------------------------------------------------

def star_statistics(aux, nea_result):
    t, det, guide, att = aux["time"], aux["detected"], aux["guide"], aux["attitude"]
    has = ~np.isnan(det) & ~np.isnan(guide) & ~np.isnan(att)
    t, det, guide, att = t[has], det[has], guide[has], att[has]
    if len(t) == 0:
        return None
    order = np.argsort(t, kind="stable")
    t, det, guide, att = t[order], det[order], guide[order], att[order]
    ratio = det[guide > 0] / guide[guide > 0]
    out = {"detected": {"mean": det.mean(), "min": det.min(), "max": det.max()},
           "attitude": {"mean": att.mean(), "min": att.min(), "max": att.max()},
           "detection_ratio_mean": ratio.mean(),
           "share_ratio_at_least_0_70": np.mean(ratio >= 0.70)}
    if nea_result is None:
        return out
    tk = nea_result["increment_times"]
    j = np.clip(np.searchsorted(t, tk), 1, len(t) - 1)
    nearest = np.where(np.abs(t[j] - tk) < np.abs(t[j - 1] - tk), j, j - 1)
    matched = np.abs(t[nearest] - tk) <= 1.0
    stars = att[nearest]
    num, den = np.zeros(3), 0.0
    for low, high in STAR_BINS:
        members = matched & (stars >= low) & (stars <= high)
        if members.sum() < 10:
            continue
        mean_stars = stars[members].mean()
        w = members.sum()
        num += w * three_sigma(nea_result["increments"][members]) / np.sqrt(mean_stars)
        den += w / mean_stars
    if den > 0:
        out["fit_k"] = num / den
    return out


# --- §4 inter-boresight angle ----------------------------------------------------------

def boresight_sky_rate_deg_s(segments):
    angle, duration = 0.0, 0.0
    for ts, qs in segments:
        if len(ts) < 2:
            continue
        v = attitude_matrix(qs)[:, 2, :]
        angle += np.sum(np.arctan2(np.linalg.norm(np.cross(v[:-1], v[1:]), axis=1),
                                   np.einsum("ij,ij->i", v[:-1], v[1:])))
        duration += ts[-1] - ts[0]
    return np.degrees(angle / duration) if duration > 0 else None


def included_angle_deg(qa, qb):
    va, vb = attitude_matrix(qa)[:, 2, :], attitude_matrix(qb)[:, 2, :]
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(va, vb), axis=1),
                                 np.einsum("ij,ij->i", va, vb)))


class SegmentSplines:
    """Unit B at any time inside one of its segments of at least `min_samples`."""

    def __init__(self, segments, min_samples):
        self.segments = [(ts, spline(ts, qs)) for ts, qs in segments if len(ts) >= min_samples]
        self.first = np.array([ts[0] for ts, _ in self.segments])
        self.last = np.array([ts[-1] for ts, _ in self.segments])

    def holding(self, t):
        """The index of the segment holding each t, or −1."""
        k = np.searchsorted(self.first, t, side="right") - 1
        ok = (k >= 0) & (t <= self.last[np.maximum(k, 0)])
        return np.where(ok, k, -1)

    def at(self, k, t):
        return self.segments[k][1](t)


def orbit_amplitude_arcsec(alpha_deg, u_deg):
    ur = np.radians(u_deg)
    design = np.column_stack([np.ones_like(ur), np.cos(ur), np.sin(ur)])
    coef, *_ = np.linalg.lstsq(design, (alpha_deg - alpha_deg.mean()) * 3600.0, rcond=None)
    return float(np.hypot(coef[1], coef[2]))


def temperature_r(alpha_deg, times, aux):
    t, temp = aux["time"], aux["mount_temp_c"]
    has = ~np.isnan(temp)
    t, temp = t[has], temp[has]
    order = np.argsort(t, kind="stable")
    t, temp = t[order], temp[order]
    j = np.clip(np.searchsorted(t, times), 1, len(t) - 1)
    nearest = np.where(np.abs(t[j] - times) < np.abs(t[j - 1] - times), j, j - 1)
    ok = np.abs(t[nearest] - times) <= 2.0
    return float(np.corrcoef(alpha_deg[ok], temp[nearest][ok])[0, 1])


def inter_boresight_angle(dual, series_a, series_b, aux_a, aux_b):
    ok = (dual["valid_a"] == 1) & (dual["valid_b"] == 1)
    qa, qb = normalised(dual["qa"][ok]), normalised(dual["qb"][ok])
    ta, tb, u, t_obc = dual["time_a"][ok], dual["time_b"][ok], dual["u"][ok], dual["time"][ok]
    alpha = included_angle_deg(qa, qb)
    rates = [r for r in (boresight_sky_rate_deg_s(series_a), boresight_sky_rate_deg_s(series_b))
             if r is not None]
    omega = np.mean(rates) if rates else 0.06
    dt = tb - ta
    out = {"mean_deg": alpha.mean(), "angle_3sigma": 3600.0 * three_sigma(alpha),
           "e_rms": omega * 3600.0 * np.sqrt(np.mean(dt * dt)),
           "e_max": omega * 3600.0 * np.max(np.abs(dt)),
           "orbit_amplitude_raw_arcsec": orbit_amplitude_arcsec(alpha, u)}
    out["paper_per_unit"] = (out["angle_3sigma"] - out["e_rms"]) / np.sqrt(2)
    # Step 6: unit B brought to t_A by its own spline.
    b = SegmentSplines(series_b, 4)
    k = b.holding(ta)
    aligned = np.full(len(ta), np.nan)
    for seg in np.unique(k[k >= 0]):
        members = k == seg
        aligned[members] = included_angle_deg(qa[members], b.at(seg, ta[members]))
    kept = ~np.isnan(aligned)
    alpha_al = aligned[kept]
    out["aligned"] = {"angle_3sigma": 3600.0 * three_sigma(alpha_al), "mean_deg": alpha_al.mean(),
                      "samples": int(kept.sum())}
    out["orbit_amplitude_arcsec"] = orbit_amplitude_arcsec(alpha_al, u[kept])
    out["temperature_r"] = {"A": temperature_r(alpha_al, t_obc[kept], aux_a),
                            "B": temperature_r(alpha_al, t_obc[kept], aux_b)}
    return out


# --- §7 the pair's relative attitude --------------------------------------------------

def relative(series_a, series_b, nea_a, nea_b):
    b = SegmentSplines(series_b, 10)
    runs = []
    for ts, qs in series_a:
        if len(ts) < 10:
            continue
        tk = grid(ts)
        k = b.holding(tk)
        qa = spline(ts, qs)(tk)
        # Runs: consecutive grid points inside one B segment.
        edges = np.flatnonzero(np.diff(k) != 0) + 1
        for idx in np.split(np.arange(len(tk)), edges):
            seg = k[idx[0]]
            if seg < 0 or len(idx) < 2:
                continue
            qb = b.at(seg, tk[idx])
            runs.append(attitude_matrix(qa[idx]) @ np.transpose(attitude_matrix(qb), (0, 2, 1)))
    if not runs:
        return None
    r_all = np.concatenate(runs)
    u, _, vt = np.linalg.svd(r_all.sum(axis=0))  # step 4
    d = np.diag([1.0, 1.0, np.linalg.det(u @ vt)])
    m = u @ d @ vt

    def delta(r):  # step 5
        e = r @ m.T
        return 0.5 * np.column_stack([e[:, 1, 2] - e[:, 2, 1], e[:, 2, 0] - e[:, 0, 2],
                                      e[:, 0, 1] - e[:, 1, 0]]) * ARCSEC_PER_RAD

    deltas = [delta(r) for r in runs]
    d_all = np.vstack(deltas)
    c = np.cov(d_all.T, ddof=1)  # step 6
    out = {"mounting_deg": float(np.degrees(np.arccos(np.clip(m[2, 2], -1, 1)))),
           "three_sigma": 3.0 * np.sqrt(np.diag(c)), "samples": len(d_all), "runs": len(runs)}
    # Step 7: scipy's Welch over each run of 256 points or more, averaged by segment.
    psd_sum, segments = np.zeros((129, 3)), 0
    for dr in deltas:
        if len(dr) < 256:
            continue
        f, p = welch(dr, fs=1.0 / PERIOD_S, window="hann", nperseg=256, noverlap=128,
                     detrend="constant", scaling="density", axis=0)
        n_seg = (len(dr) - 256) // 128 + 1
        psd_sum += p * n_seg
        segments += n_seg
    if segments:
        psd = psd_sum / segments
        white = psd[f >= 0.125].mean(axis=0)  # step 8
        out["white_3sigma"] = 3.0 * np.sqrt(white * 0.25)
        out["low_3sigma"] = 3.0 * np.sqrt(np.maximum(0.0, np.diag(c) - white * 0.25))
        out["psd_segments"] = segments
    if nea_a is not None and nea_b is not None:  # step 9
        da, db = nea_a["nea_detrended"], nea_b["nea_detrended"]
        ratio = (da[0] ** 2 + da[1] ** 2) / (db[0] ** 2 + db[1] ** 2)
        rows, rhs = [], []
        for i in range(3):
            for j in range(i, 3):
                row = np.zeros(6)
                if i == j:
                    row[i] = 1.0
                row[3:] = m[i, :] * m[j, :]
                rows.append(row)
                rhs.append(c[i, j])
        rows.append(np.array([1.0, 1.0, 0.0, -ratio, -ratio, 0.0]))
        rhs.append(0.0)
        v, *_ = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)
        split = 3.0 * np.sqrt(np.maximum(0.0, v))
        out["per_unit"] = {"A": split[:3], "B": split[3:], "ratio": ratio}
    return out


# --- the stored interval ---------------------------------------------------------------

# A unit's 2 s series are stored in blocks of columns (lib/store/src/sample_blocks.hpp):
# a header of 8 bytes whose last 4 are the sample count n, then n values of each column.
ATTITUDE_COLUMNS = [("time", "<f8"), ("q0", "<f8"), ("q1", "<f8"), ("q2", "<f8"), ("q3", "<f8"),
                    ("valid", "u1"), ("mode", "u1"), ("source", "<i8")]
AUX_COLUMNS = [("time", "<f8"), ("present", "u1"), ("detected", "<i4"), ("guide", "<i4"),
               ("attitude", "<i4"), ("mount_temp_c", "<f8"), ("detector_temp_c", "<f8"),
               ("gray_dn", "<f8"), ("integration_ms", "<f8"), ("source", "<i8")]


def read_blocks(con, table, unit_id, columns):
    parts = {name: [] for name, _ in columns}
    for (data,) in con.execute(f"SELECT data FROM {table} WHERE unit_id = ? ORDER BY block",
                               (unit_id,)):
        n = int.from_bytes(data[4:8], "little")
        at = 8
        for name, dtype in columns:
            column = np.frombuffer(data, dtype=dtype, count=n, offset=at)
            parts[name].append(column)
            at += n * column.itemsize
    return {name: np.concatenate(p) if p else np.array([], dtype=dtype)
            for (name, dtype), p in zip(columns, parts.values())}


def load(db, unit_a, unit_b):
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    units = dict(con.execute("SELECT name, id FROM unit"))
    data = {}
    for name in (unit_a, unit_b):
        att = read_blocks(con, "attitude_block", units[name], ATTITUDE_COLUMNS)
        aux = read_blocks(con, "aux_block", units[name], AUX_COLUMNS)
        stars = (aux["present"] & 1) != 0
        mount = (aux["present"] & 2) != 0
        absent_if = lambda column, has: np.where(has, column.astype(float), np.nan)
        data[name] = {"t": att["time"],
                      "q": np.column_stack([att["q0"], att["q1"], att["q2"], att["q3"]]),
                      "valid": att["valid"].astype(float), "mode": att["mode"].astype(float),
                      "aux": {"time": aux["time"],
                              "detected": absent_if(aux["detected"], stars),
                              "guide": absent_if(aux["guide"], stars),
                              "attitude": absent_if(aux["attitude"], stars),
                              "mount_temp_c": absent_if(aux["mount_temp_c"], mount)}}
    dual = np.array(con.execute(
        "SELECT time, arg_lat_deg, time_a, qa0, qa1, qa2, qa3, valid_a, time_b, qb0, qb1, qb2, qb3, "
        "valid_b FROM dual_sample ORDER BY time").fetchall(), dtype=float)
    data["dual"] = {"time": dual[:, 0], "u": dual[:, 1], "time_a": dual[:, 2], "qa": dual[:, 3:7],
                    "valid_a": dual[:, 7], "time_b": dual[:, 8], "qb": dual[:, 9:13],
                    "valid_b": dual[:, 13]}
    return data


def axes(v):
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("db")
    p.add_argument("--unit-a", default="APS")
    p.add_argument("--unit-b", default="CCD")
    args = p.parse_args()
    data = load(args.db, args.unit_a, args.unit_b)
    result = {"units": {}}
    series, neas = {}, {}
    for name in (args.unit_a, args.unit_b):
        d = data[name]
        series[name] = prepare(d["t"], d["q"], d["valid"], d["mode"], 1.5)
        neas[name] = nea(series[name])
        unit = {}
        if neas[name] is not None:
            unit.update({k: axes(neas[name][k]) for k in ("nea", "nea_white", "nea_detrended")})
        residuals = sliding_window_residuals(series[name])
        if residuals is not None:
            total = three_sigma(residuals)
            unit["total"] = axes(total)
            if neas[name] is not None:
                unit["lsfe"] = axes(np.sqrt(np.maximum(0.0, total ** 2 - neas[name]["nea_white"] ** 2)))
        stars = star_statistics(d["aux"], neas[name])
        if stars is not None:
            unit["stars"] = {"attitude": {"mean": float(stars["attitude"]["mean"])},
                             "detection_ratio_mean": float(stars["detection_ratio_mean"])}
            if "fit_k" in stars:
                unit["stars"]["fit"] = {"k": axes(stars["fit_k"])}
        rate = boresight_sky_rate_deg_s(series[name])
        if rate is not None:
            unit["sky_rate_deg_s"] = float(rate)
        result["units"][name] = unit
    a, b = data[args.unit_a], data[args.unit_b]
    angle = inter_boresight_angle(data["dual"], series[args.unit_a], series[args.unit_b],
                                  a["aux"], b["aux"])
    result["angle"] = {
        "mean_deg": float(angle["mean_deg"]), "angle_3sigma": float(angle["angle_3sigma"]),
        "e_rms": float(angle["e_rms"]), "e_max": float(angle["e_max"]),
        "paper": {"per_unit": float(angle["paper_per_unit"])},
        "aligned": {k: float(v) for k, v in angle["aligned"].items()},
        "orbit_amplitude_arcsec": angle["orbit_amplitude_arcsec"],
        "orbit_amplitude_raw_arcsec": angle["orbit_amplitude_raw_arcsec"],
        "temperature_correlation": {args.unit_a: {"r": angle["temperature_r"]["A"]},
                                    args.unit_b: {"r": angle["temperature_r"]["B"]}}}
    wide = {name: prepare(data[name]["t"], data[name]["q"], data[name]["valid"], data[name]["mode"], 5.0)
            for name in (args.unit_a, args.unit_b)}
    rel = relative(wide[args.unit_a], wide[args.unit_b], neas[args.unit_a], neas[args.unit_b])
    if rel is not None:
        out = {"mounting_deg": rel["mounting_deg"], "samples": rel["samples"], "runs": rel["runs"],
               "three_sigma": axes(rel["three_sigma"])}
        if "white_3sigma" in rel:
            out.update({"white_3sigma": axes(rel["white_3sigma"]), "low_3sigma": axes(rel["low_3sigma"]),
                        "psd": {"segments": rel["psd_segments"]}})
        if "per_unit" in rel:
            out["per_unit"] = {args.unit_a: axes(rel["per_unit"]["A"]),
                               args.unit_b: axes(rel["per_unit"]["B"]),
                               "ratio": float(rel["per_unit"]["ratio"])}
        result["relative"] = out
    json.dump(result, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
