#!/usr/bin/python3
"""The GLM oracle: nipy 0.5's GeneralLinearModel on a design and data given as files, as JSON.

  nipy_glm.py DESIGN.tsv DATA.f32 TIMEPOINTS VOXELS WEIGHTS

DESIGN.tsv: a header of names, a row per time point (boldray's writeDesignTsv). DATA.f32:
float32, time point after time point, VOXELS values each. WEIGHTS: the contrast, comma-separated;
an F contrast's rows joined by ';' (then each model has its F as "stat" and z, no effect).
Prints {"ols": {...}, "ar1": {...}}, each with the contrast's effect, variance and z per voxel
(GeneralLinearModel.fit(Y, model), .contrast(c)); "ar1" also has each voxel's AR(1) bin ×100.
"""
import json
import sys
import warnings

import numpy as np
from nipy.modalities.fmri.glm import GeneralLinearModel


def main():
    design_path, data_path, n, v, weights = sys.argv[1:6]
    x = np.loadtxt(design_path, skiprows=1, delimiter="\t", ndmin=2)
    y = np.fromfile(data_path, dtype=np.float32).reshape(int(n), int(v)).astype(np.float64)
    rows = [[float(w) for w in row.split(",")] for row in weights.split(";")]
    c = np.array(rows[0]) if len(rows) == 1 else np.array(rows)
    out = {}
    for model in ("ols", "ar1"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            glm = GeneralLinearModel(x)
            glm.fit(y, model=model)
            con = glm.contrast(c, contrast_type="t" if len(rows) == 1 else "F")
            z = con.z_score()
        if len(rows) == 1:
            out[model] = {"effect": np.ravel(con.effect).tolist(),
                          "variance": np.ravel(con.variance).tolist(), "z": np.ravel(z).tolist()}
        else:
            out[model] = {"stat": np.ravel(con.stat()).tolist(), "z": np.ravel(z).tolist()}
        if model == "ar1":
            out[model]["bins"] = np.rint(np.asarray(glm.labels_) * 100).astype(int).tolist()
    json.dump(out, sys.stdout)


main()
