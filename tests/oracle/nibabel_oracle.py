#!/usr/bin/python3
"""The nibabel oracle: prints what nibabel reads from NIfTI files, as JSON.

Run with Debian's /usr/bin/python3 (python3-nibabel). The tests compare boldray's reader with
this output; nothing here is pasted into the tests as numbers.

  nibabel_oracle.py FILE          one JSON object
  nibabel_oracle.py --many F...   a JSON list, one object per file (with "status")
"""
import json
import sys
import warnings

import nibabel as nib
import numpy as np


def matrix(m):
    return None if m is None else np.asarray(m, dtype=np.float64).tolist()


def describe(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            img = nib.load(path)
        except Exception as e:  # nibabel rejects the file
            return {"path": path, "status": "rejected", "error": str(e)}
        kind = type(img).__name__
        if kind not in ("Nifti1Image", "Nifti2Image", "Nifti1Pair", "Nifti2Pair"):
            return {"path": path, "status": "other", "kind": kind}
        hdr = img.header
        try:
            data = np.asanyarray(img.dataobj)
        except Exception as e:
            return {"path": path, "status": "rejected", "error": str(e)}
        dtype = hdr.get_data_dtype()
        if dtype.names:  # RGB(A): boldray reads luminance
            rgb = [data[c].astype(np.float64) for c in ("R", "G", "B")]
            values = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2]
            dtype_name = "RGB24" if len(dtype.names) == 3 else "RGBA32"
        elif np.iscomplexobj(data):
            values = np.abs(data).astype(np.float64)
            dtype_name = dtype.newbyteorder("=").name
        else:
            values = data.astype(np.float64)
            dtype_name = dtype.newbyteorder("=").name
        flat = values.reshape(-1, order="F")
        picks = {0, len(flat) - 1}
        finite = np.flatnonzero(np.isfinite(flat) & (flat != 0))
        if len(finite):
            picks |= {int(finite[0]), int(finite[len(finite) // 2]), int(finite[-1]),
                      int(finite[np.argmax(flat[finite])])}
        # img.header has its scaling reset after loading; the file's lives in the data proxy.
        slope = float(getattr(img.dataobj, "slope", 1.0))
        inter = float(getattr(img.dataobj, "inter", 0.0))
        try:
            qform = matrix(hdr.get_qform())
        except Exception:
            qform = None
        return {
            "path": path,
            "status": "ok",
            "kind": kind,
            "shape": list(img.shape),
            "datatype": dtype_name,
            "best_affine": matrix(hdr.get_best_affine()),
            "qform": qform,
            "sform": matrix(hdr.get_sform()),
            "qform_code": int(hdr["qform_code"]),
            "sform_code": int(hdr["sform_code"]),
            "zooms": [float(z) for z in hdr.get_zooms()],
            "slope": slope,
            "inter": inter,
            "axcodes": "".join(nib.aff2axcodes(hdr.get_best_affine())),
            "values": [[int(i), None if not np.isfinite(flat[i]) else float(flat[i])]
                       for i in sorted(picks)],
        }


def main(argv):
    if argv and argv[0] == "--many":
        print(json.dumps([describe(p) for p in argv[1:]]))
    else:
        print(json.dumps(describe(argv[0])))


if __name__ == "__main__":
    main(sys.argv[1:])
