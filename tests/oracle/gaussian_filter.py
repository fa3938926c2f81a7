#!/usr/bin/python3
"""scipy.ndimage.gaussian_filter (python3-scipy) as the oracle of `--smooth-fwhm`.

  gaussian_filter.py DATA.f32 NX NY NZ SX SY SZ   prints the smoothed volume as a JSON list

DATA.f32: NX*NY*NZ float32 values, x fastest; SX SY SZ: sigma per axis in voxels.
"""
import json
import sys

import numpy as np
from scipy.ndimage import gaussian_filter

path, dims, sigmas = sys.argv[1], [int(v) for v in sys.argv[2:5]], [float(v) for v in sys.argv[5:8]]
volume = np.fromfile(path, dtype=np.float32).reshape(dims, order="F")
out = gaussian_filter(volume, sigma=sigmas, mode="reflect", truncate=4.0)
json.dump([float(v) for v in out.ravel(order="F")], sys.stdout)
