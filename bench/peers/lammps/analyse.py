#!/usr/bin/python3
"""Analyse one run of bench/peers/lammps/shear2d.in (the LAMMPS peer of granmix's shear cell).

Reads RUN/log.lammps, RUN/ts_stress.txt, RUN/ts_struct.txt and RUN/grains.lammpstrj and prints one
JSON object (also written to --json FILE) with

  mu, mu_err                 μ = −⟨P_xy⟩/⟨P_yy⟩ (LAMMPS pressure tensor P = −σ; reported positive)
  phi, phi_err               packing fraction Σπr²/(L_x L_y)
  coordination(_err)         mean contacts per grain (compute contact/atom, all grains, rattlers included)
  sigma_yy_over_P(_err)      ⟨P_yy⟩/P, P = 1
  delta_v, delta_v_err       δv = √(⟨v_y²⟩ − ⟨v_y⟩²) over all grains and dump frames   [γ̇d]
  psi, psi_err               Ψ = ∫₀^τ0 C(τ) dτ, C = normalised v_y autocorrelation, τ0 = first zero
                             crossing of C (linear interpolation between samples)          [t_i]
  D_einstein, D_einstein_err ½ slope of a straight line (free intercept) fitted to Δ(τ) = ⟨(y(t+τ)−y(t))²⟩
                             on the window fit_window_strain                               [γ̇d²]
  D_green_kubo(_err)         δv² Ψ                                                          [γ̇d²]

Statistics: every value is computed from the whole measurement; its standard error is the standard
deviation (ddof = 1) of the same quantity over `--blocks` consecutive, equal blocks divided by √blocks
(blocks long compared with the correlation times: Ψγ̇ ≈ 0.1 strain, blocks of ≥ 1 strain).

Unwrapped y: LAMMPS writes yu = y + iy·L_y(t); the barostat dilates y affinely about the cell centre,
so y is taken in reduced form ((y − ylo)/L_y + iy)·⟨L_y⟩, which removes that affine displacement.

Usage: /usr/bin/python3 analyse.py RUN [--blocks 5] [--fit-window A,B] [--json OUT.json]
       [--curves OUT_PREFIX]   (writes OUT_PREFIX_vacf.csv and OUT_PREFIX_msd.csv, small)
"""
import argparse
import json
import math
import os
import re
import sys

import numpy as np

P_EXT = 1.0  # imposed normal stress (units: P = 1)


def read_log(path):
    text = open(path).read()
    m = re.search(r"^MEASURE_START step (\d+) time (\S+) dt (\S+) gdot (\S+) N (\d+) agrains (\S+)", text, re.M)
    if not m:
        raise SystemExit(f"{path}: no MEASURE_START line (run incomplete?)")
    info = dict(step0=int(m.group(1)), time0=float(m.group(2)), dt=float(m.group(3)), gdot=float(m.group(4)),
                N=int(m.group(5)), grain_area=float(m.group(6)))
    loops = re.findall(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", text, re.M)
    info["loops"] = [(float(a), int(b), int(c), int(d)) for a, b, c, d in loops]
    info["complete"] = "MEASURE_END" in text
    return info


def read_avetime(path):
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
    return np.array(rows, dtype=float)


def read_dump(path, n_atoms):
    """Frames of a 'dump custom id x yu iy vx vy' file sorted by id: steps, ylo, yhi, data[frame, atom, col]."""
    with open(path) as f:
        lines = f.read().split("\n")
    per = 9 + n_atoms
    nframes = len(lines) // per
    if nframes == 0:
        raise SystemExit(f"{path}: no complete frame")
    steps = np.array([int(lines[k * per + 1]) for k in range(nframes)])
    ylo = np.array([float(lines[k * per + 6].split()[0]) for k in range(nframes)])
    yhi = np.array([float(lines[k * per + 6].split()[1]) for k in range(nframes)])
    cols = lines[8].split()[2:]
    body = " ".join(" ".join(lines[k * per + 9:(k + 1) * per]) for k in range(nframes))
    data = np.array(body.split(), dtype=float).reshape(nframes, n_atoms, len(cols))
    return steps, ylo, yhi, {c: data[:, :, i] for i, c in enumerate(cols)}


def autocorr_fft(a):
    """⟨a(t) a(t+k)⟩ over t and columns, for k = 0..T−1 (a: T × M, unbiased by the number of origins)."""
    T = a.shape[0]
    n = 1 << (2 * T - 1).bit_length()
    f = np.fft.rfft(a, n=n, axis=0)
    acf = np.fft.irfft(f * np.conj(f), n=n, axis=0)[:T].sum(axis=1)
    return acf / (a.shape[1] * (T - np.arange(T)))


def msd_fft(y):
    """⟨(y(t+k) − y(t))²⟩ over t and columns, k = 0..T−1 (y: T × M)."""
    T = y.shape[0]
    d = np.square(y).sum(axis=1)
    d = np.append(d, 0.0)
    s2 = autocorr_fft(y) * y.shape[1] * (T - np.arange(T))
    q = 2.0 * d[:T].sum()
    s1 = np.zeros(T)
    for k in range(T):
        q -= d[k - 1] + d[T - k]
        s1[k] = q / (T - k)
    return (s1 - 2.0 * s2 / (T - np.arange(T))) / y.shape[1]


def psi_from_vacf(c, dt):
    """Integral of the normalised VACF c (c[0] = 1) up to its first zero crossing (trapezoid)."""
    neg = np.nonzero(c <= 0.0)[0]
    if len(neg) == 0:
        return float(np.trapz(c, dx=dt)), (len(c) - 1) * dt, False
    k = neg[0]
    frac = c[k - 1] / (c[k - 1] - c[k])  # zero between samples k−1 and k
    area = np.trapz(c[:k], dx=dt) + 0.5 * c[k - 1] * frac * dt
    return float(area), (k - 1 + frac) * dt, True


def einstein(y, sample_strain, window, gdot):
    """½ slope of Δ(τ) vs τ on window (in strain), D in units γ̇d² (Δ in d², τ in strain)."""
    msd = msd_fft(y)
    lag = np.arange(len(msd)) * sample_strain
    sel = (lag >= window[0] - 1e-12) & (lag <= window[1] + 1e-12)
    if sel.sum() < 3:
        raise SystemExit(f"fit window {window} strain has fewer than 3 lags (run or block too short)")
    slope, _ = np.polyfit(lag[sel], msd[sel], 1)
    return 0.5 * slope, lag, msd


def block_err(values):
    v = np.asarray(values, dtype=float)
    return float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--blocks", type=int, default=5)
    ap.add_argument("--fit-window", default="auto",
                    help="Einstein fit window in strain 'A,B' (default: A = max(0.5, 5Ψγ̇), B = min(A+1, block/2))")
    ap.add_argument("--json")
    ap.add_argument("--curves")
    args = ap.parse_args()

    info = read_log(os.path.join(args.run, "log.lammps"))
    dt, gdot, N = info["dt"], info["gdot"], info["N"]
    stress = read_avetime(os.path.join(args.run, "ts_stress.txt"))   # step Pxx Pyy Pxy (interval means)
    struct = read_avetime(os.path.join(args.run, "ts_struct.txt"))   # step Ly xy phi Z (instantaneous)
    nb = args.blocks

    # ---- rheology (time series)
    bs = np.array_split(np.arange(len(stress)), nb)
    pyy, pxy = stress[:, 2], stress[:, 3]
    mu = -pxy.mean() / pyy.mean()
    mu_b = [-pxy[b].mean() / pyy[b].mean() for b in bs]
    syy_b = [pyy[b].mean() / P_EXT for b in bs]
    bt = np.array_split(np.arange(len(struct)), nb)
    phi, Z = struct[:, 3], struct[:, 4]
    # actual shear rate: d(xy)/dt / L_y, xy unwrapped across flips (jumps of ±L_x)
    lx = info["grain_area"] / (phi * struct[:, 1])
    xy = struct[:, 2].copy()
    jumps = np.diff(xy)
    corr = np.where(jumps < -0.5 * lx[1:], lx[1:], np.where(jumps > 0.5 * lx[1:], -lx[1:], 0.0))
    xy[1:] += np.cumsum(corr)
    tsteps = struct[:, 0]
    rate = np.diff(xy) / (np.diff(tsteps) * dt) / (0.5 * (struct[1:, 1] + struct[:-1, 1]))
    # barostat check: over each sample interval Δln L_y = ⟨σ_yy − P⟩Δt/(P τ_p,eff) (first-order law)
    ly_at = dict(zip(struct[:, 0].astype(int), struct[:, 1]))
    nsamp = int(round(np.median(np.diff(stress[:, 0]))))
    pairs = [(ly_at[s - nsamp], ly_at[s], p) for s, p in zip(stress[:, 0].astype(int), pyy)
             if s - nsamp in ly_at and s in ly_at]
    a = np.array(pairs)
    tau_p_eff = 1.0 / np.polyfit((a[:, 2] - P_EXT) / P_EXT * nsamp * dt, np.log(a[:, 1] / a[:, 0]), 1)[0]

    # ---- grains (dump)
    steps, ylo, yhi, g = read_dump(os.path.join(args.run, "grains.lammpstrj"), N)
    dstep = np.diff(steps)
    if len(dstep) == 0 or np.any(dstep != dstep[0]):
        raise SystemExit("dump frames are not equally spaced")
    tau = dstep[0] * dt                       # time between frames [t_i]
    sample_strain = tau * gdot
    ly = yhi - ylo
    y_red = (g["yu"] - g["iy"] * ly[:, None] - ylo[:, None]) / ly[:, None] + g["iy"]
    y = y_red * ly.mean()
    vy = g["vy"]
    fb = np.array_split(np.arange(len(steps)), nb)

    def dv_of(v):
        return float(np.sqrt(np.mean(v * v) - np.mean(v) ** 2))

    dv = dv_of(vy)
    dv_b = [dv_of(vy[b]) for b in fb]

    def psi_of(v):
        a = v - v.mean()
        c = autocorr_fft(a)
        c = c / c[0]
        return psi_from_vacf(c, tau) + (c,)

    psi, t0, crossed, vacf = psi_of(vy)
    psi_b = [psi_of(vy[b])[0] for b in fb]

    block_strain = len(fb[0]) * sample_strain
    if args.fit_window == "auto":
        a = max(0.5, round(5.0 * psi * gdot, 2))
        b = min(a + 1.0, 0.5 * block_strain)
        window = (a, b)
    else:
        window = tuple(float(s) for s in args.fit_window.split(","))
    D_e, lag, msd = einstein(y, sample_strain, window, gdot)
    D_e_b = [einstein(y[b], sample_strain, window, gdot)[0] for b in fb]

    dv_g = dv / gdot                          # δv in γ̇d
    D_gk = dv_g ** 2 * psi * gdot             # δv² Ψ in γ̇d² = (δv/γ̇d)² (Ψγ̇)
    D_gk_b = [(d / gdot) ** 2 * p * gdot for d, p in zip(dv_b, psi_b)]

    out = {
        "mu": float(mu), "mu_err": block_err(mu_b),
        "phi": float(phi.mean()), "phi_err": block_err([phi[b].mean() for b in bt]),
        "coordination": float(Z.mean()), "coordination_err": block_err([Z[b].mean() for b in bt]),
        "delta_v": dv_g, "delta_v_err": block_err(dv_b) / gdot,
        "psi": psi, "psi_err": block_err(psi_b),
        "D_einstein": float(D_e), "D_einstein_err": block_err(D_e_b),
        "D_green_kubo": float(D_gk), "D_green_kubo_err": block_err(D_gk_b),
        "sigma_yy_over_P": float(pyy.mean() / P_EXT), "sigma_yy_over_P_err": block_err(syy_b),
        "sigma_xx_over_P": float(stress[:, 1].mean() / P_EXT),
        "fit_window_strain": list(window),
        "vacf_first_zero_t": t0, "vacf_crossed_zero": crossed,
        "barostat_tau_p_effective": float(tau_p_eff),
        "inertial_number": gdot, "shear_rate_actual_over_nominal": float(rate.mean() / gdot),
        "grains": N, "time_step": dt, "measured_strain": float((steps[-1] - steps[0]) * dt * gdot),
        "frames": int(len(steps)), "frame_strain": sample_strain, "blocks": nb,
        "units": {"delta_v": "gamma_dot*d", "psi": "t_i", "D": "gamma_dot*d^2", "stress": "P"},
        "code": "LAMMPS 29Sep2021 update 2 (Debian 20220106), bench/peers/lammps/shear2d.in",
    }
    if args.curves:
        nmax = min(len(vacf), int(round(5 * max(t0, tau) / tau)) + 1)
        np.savetxt(args.curves + "_vacf.csv", np.column_stack([np.arange(nmax) * tau, vacf[:nmax]]),
                   delimiter=",", header="lag_t_i,vacf_normalised", comments="", fmt="%.6g")
        keep = lag <= min(3.0, lag[-1] / 2)
        idx = np.unique(np.round(np.geomspace(1, keep.sum() - 1, 120)).astype(int))
        idx = np.concatenate([[0], idx])
        np.savetxt(args.curves + "_msd.csv", np.column_stack([lag[idx], msd[idx]]), delimiter=",",
                   header="lag_strain,msd_y_d2", comments="", fmt="%.6g")
    text = json.dumps(out, indent=1)
    print(text)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    sys.exit(main())
