#!/usr/bin/python3
"""scipy.ndimage.binary_erosion (python3-scipy) as the oracle of a label layer's `outline`.

  label_outline.py LABELS.nii[.gz]   prints, as JSON, the outline: for each voxel (x fastest) its
                                     label where it lies on its label's boundary, else 0

A voxel is on the boundary of label L when it holds L and the binary erosion of (labels == L) by
the 6-connected cross (scipy's default structure in 3D, outside counted as background) drops it.
The image is read by nibabel, the second oracle of the file's voxels.
"""
import json
import sys

import nibabel as nib
import numpy as np
from scipy.ndimage import binary_erosion

labels = np.asarray(nib.load(sys.argv[1]).dataobj).astype(np.int64)
outline = np.zeros_like(labels)
for label in np.unique(labels):
    if label == 0:
        continue
    region = labels == label
    boundary = region & ~binary_erosion(region)
    outline[boundary] = label
json.dump([int(v) for v in outline.ravel(order="F")], sys.stdout)
