#!/usr/bin/python3
"""z from t with scipy (python3-scipy): the z whose upper tail equals t's, for each T:DOF given.

  t_to_z.py T:DOF ...   prints a JSON list of z
"""
import json
import sys

from scipy.stats import norm, t

out = []
for arg in sys.argv[1:]:
    value, dof = (float(x) for x in arg.split(":"))
    tail = t.sf(abs(value), dof)
    z = norm.isf(tail)
    out.append(z if value >= 0 else -z)
json.dump(out, sys.stdout)
