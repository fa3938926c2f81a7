#!/usr/bin/python3
"""The design-matrix oracle: what nipy 0.5 (python3-nipy) makes of a run's events, as JSON.

  nipy_design.py SPEC.json

SPEC: {"tr", "n", "events": [[onset, duration, amplitude, trial_type], ...], "hrf", "drift",
"high_pass", "order", "oversampling"}. Prints {"nipy": {name: column}, "nilearn": {name: column}}:
"nipy" is nipy's own design matrix where nipy has the model (make_dmtx with hrf_model "spm", drift
"cosine" or "polynomial"); "nilearn" is the design by nilearn's definitions (its HRF kernels, its
cosine basis), evaluated here with scipy's gamma density on nipy's sampling, convolution and
orthogonalization, for the models where nipy's own kernels differ from nilearn's (Glover, the
derivatives: nipy shifts the gammas by dt / dispersion and a derivative's onset by onset / dt).
"""
import json
import sys
import warnings

import numpy as np
from nipy.modalities.fmri import design_matrix as dm
from nipy.modalities.fmri import experimental_paradigm as ep
from nipy.modalities.fmri import hemodynamic_models as hm
from scipy.stats import gamma


def nilearn_gamma_difference(tr, oversampling, onset=0.0, delay=6, undershoot=16.0,
                             dispersion=1.0, u_dispersion=1.0, ratio=0.167, time_length=32.0):
    dt = tr / oversampling
    t = np.linspace(0, time_length, np.rint(time_length / dt).astype(int)) - onset
    h = (gamma.pdf(t, delay / dispersion, loc=dt, scale=dispersion)
         - ratio * gamma.pdf(t, undershoot / u_dispersion, loc=dt, scale=u_dispersion))
    return h / h.sum()


def nilearn_kernels(hrf, tr, oversampling):
    glover = dict(undershoot=12.0, dispersion=0.9, u_dispersion=0.9, ratio=0.35)
    shape = glover if hrf.startswith("glover") else {}
    h = nilearn_gamma_difference(tr, oversampling, **shape)
    kernels = [h]
    if "derivative" in hrf:
        kernels.append((h - nilearn_gamma_difference(tr, oversampling, onset=0.1, **shape)) / 0.1)
    if "dispersion" in hrf:
        kernels.append((h - nilearn_gamma_difference(tr, oversampling, dispersion=1.01)) / 0.01)
    return kernels


def nilearn_regressors(onsets, durations, amplitudes, hrf, frametimes, oversampling):
    regressor, hr_times = hm._sample_condition((onsets, durations, amplitudes), frametimes,
                                               oversampling)
    conv = np.array([np.convolve(regressor, k)[:regressor.size]
                     for k in nilearn_kernels(hrf, frametimes[1] - frametimes[0], oversampling)])
    return hm._orthogonalize(hm._resample_regressor(conv, hr_times, frametimes))


def nilearn_cosine(frametimes, high_pass):
    n = len(frametimes)
    dt = (frametimes[-1] - frametimes[0]) / (n - 1)
    order = min(n - 1, int(np.floor(2 * n * high_pass * dt)))
    return {"cosine%02d" % k: (np.sqrt(2.0 / n) * np.cos(np.pi / n * (np.arange(n) + 0.5) * k))
            for k in range(1, order + 1)}


def main():
    spec = json.load(open(sys.argv[1]))
    tr, n, oversampling = spec["tr"], spec["n"], spec["oversampling"]
    frametimes = np.arange(n) * tr
    events = spec["events"]
    types = sorted({e[3] for e in events})
    out = {"nipy": {}, "nilearn": {}}
    for t in types:
        rows = [e for e in events if e[3] == t]
        onsets, durations, amplitudes = (np.array([e[k] for e in rows], float) for k in range(3))
        columns = nilearn_regressors(onsets, durations, amplitudes, spec["hrf"], frametimes,
                                     oversampling)
        suffixes = ["", "_derivative", "_dispersion"][:columns.shape[1]]
        for s, c in zip(suffixes, columns.T):
            out["nilearn"][t + s] = c.tolist()
    if spec["drift"] == "cosine":
        for name, c in nilearn_cosine(frametimes, spec["high_pass"]).items():
            out["nilearn"][name] = c.tolist()
    if spec["hrf"] == "spm" and oversampling == 16:  # nipy's own pipeline (it fixes 16)
        paradigm = ep.BlockParadigm(con_id=[e[3] for e in events], onset=[e[0] for e in events],
                                    duration=[e[1] for e in events],
                                    amplitude=[e[2] for e in events])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            x, names = dm.dmtx_light(frametimes, paradigm, hrf_model="spm",
                                     drift_model=spec["drift"], hfcut=1.0 / spec["high_pass"],
                                     drift_order=spec["order"])
        for name, c in zip(names, x.T):
            out["nipy"][name] = c.tolist()
    json.dump(out, sys.stdout)


main()
