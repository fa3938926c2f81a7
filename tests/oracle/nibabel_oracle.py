#!/usr/bin/python3
"""The nibabel oracle: prints what nibabel reads from a NIfTI file, as JSON.

Run with Debian's /usr/bin/python3 (python3-nibabel). The tests compare boldray's reader with
this output; nothing here is pasted into the tests as numbers.
"""
import json
import sys

import nibabel as nib
import numpy as np


def main(path):
    img = nib.load(path)
    hdr = img.header
    data = np.asanyarray(img.dataobj)
    flat = data.reshape(-1, order="F").astype(np.float64)
    nonzero = np.flatnonzero(np.nan_to_num(flat))
    picks = {0, len(flat) - 1, int(np.nanargmax(flat))}
    if len(nonzero):
        picks |= {int(nonzero[0]), int(nonzero[len(nonzero) // 2]), int(nonzero[-1])}
    picks = sorted(picks)
    slope, inter = hdr.get_slope_inter()
    out = {
        "shape": list(img.shape),
        "datatype": str(hdr.get_data_dtype().newbyteorder("=").name),
        "best_affine": hdr.get_best_affine().tolist(),
        "qform_code": int(hdr["qform_code"]),
        "sform_code": int(hdr["sform_code"]),
        "zooms": [float(z) for z in hdr.get_zooms()],
        "slope": None if slope is None else float(slope),
        "inter": None if inter is None else float(inter),
        "axcodes": "".join(nib.aff2axcodes(hdr.get_best_affine())),
        "values": [[int(i), None if np.isnan(flat[i]) else float(flat[i])] for i in picks],
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1])
