"""Synth datasets 1 and 2 for the Python tests: the folders CTest's synthetic_datasets fixture
made (BOLDRAY_TEST_DATASETS, once per build tree), else made here for a script run alone. Making
them in each test again cost 2 s a dataset in the Release tree and 7-14 s under the sanitizers."""
import os
import subprocess


def synth_dataset(boldray, dataset, work):
    """The folder holding synth dataset `dataset` (1 or 2, seed 1): anat.nii.gz, func.nii.gz; or
    for 0 the run of real SNR `synth --realistic` makes (seed 1, with events.tsv). Read it; write
    nothing there (other tests read it too)."""
    name = f"dataset{dataset}" if dataset else "realistic"
    made = os.path.join(os.environ.get("BOLDRAY_TEST_DATASETS", ""), name)
    if os.environ.get("BOLDRAY_TEST_DATASETS") and os.path.exists(os.path.join(made, "func.nii.gz")):
        return made
    folder = os.path.join(work, "synth-" + name)
    if not os.path.exists(os.path.join(folder, "func.nii.gz")):
        what = ["--dataset", str(dataset)] if dataset else ["--realistic"]
        subprocess.run([boldray, "synth", *what, "--out", folder], check=True, capture_output=True)
    return folder
