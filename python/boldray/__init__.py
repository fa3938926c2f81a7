"""boldray: volume ray casting of structural MRI and 4D functional MRI (BOLD), from Python.

    import boldray
    study = boldray.Study("T1.nii.gz", "bold.nii.gz", baseline=10)
    image = study.render(mode="combined", azimuth=135, elevation=25)   # (H, W, 4) uint8

`anat` and `func` are each a path, a nibabel image (its affine and header honoured exactly as its
file's would be) or an ``(array, affine)`` pair. Options are the command line's with underscores:
``Study(..., measure="percent", blocks=(30, 30))``, ``render(..., neg_cmap="none", clip=[(1, 0,
0, 0)])``. Errors are ``ValueError`` (bad options or data) or ``OSError`` (a file that cannot be
read), with the command line's one-line message.
"""

import io as _io
import json
import os
import sys

import numpy as np

from . import _boldray

__all__ = ["Study", "LiveStudy", "Image", "Interactive", "follow", "info", "show", "version"]

version = _boldray.version()
# The engine's option table (`boldray options --json`): every keyword's kind, by its CLI name.
_OPTIONS = {row["name"]: row for row in json.loads(_boldray.option_table())}

# NIfTI datatype codes of the numpy dtypes boldray reads (nifti1.h).
_DATATYPES = {
    np.dtype(np.uint8): 2, np.dtype(np.int16): 4, np.dtype(np.int32): 8,
    np.dtype(np.float32): 16, np.dtype(np.float64): 64, np.dtype(np.int8): 256,
    np.dtype(np.uint16): 512, np.dtype(np.uint32): 768, np.dtype(np.int64): 1024,
    np.dtype(np.uint64): 1280, np.dtype(np.complex64): 32, np.dtype(np.complex128): 1792,
}


def info(path):
    """The header summary of a NIfTI file, as ``boldray info --json`` prints it."""
    import json
    path = _path(path)
    return json.loads(_boldray.info_json(path))


def _path(p):
    p = os.fspath(p)
    if not os.path.exists(p):
        raise FileNotFoundError(f"boldray: {p}: cannot open for reading (missing or no permission)")
    return p


def _text(value, kind=""):
    """One value as the command line's text: 3.5, "20,180" for a sequence, "64x48" for a size."""
    if kind == "size" and not isinstance(value, str):
        return f"{value[0]}x{value[1]}"
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple, np.ndarray)):
        return ",".join(_text(v) for v in value)
    if isinstance(value, (float, np.floating)):
        return repr(float(value))  # the shortest text that parses back to the same number
    return str(value)


def _overlay_text(layer, store=None):
    """One overlay layer as ``--overlay``'s text: "FILE[:key=value,...]" as it is, or IMAGE, or
    (IMAGE, {key: value}) — IMAGE a path, a nibabel image or an ``(array, affine)`` pair (held in
    a file by ``store``), ``labels`` a name or a list of names or True, ``outline`` True."""
    if isinstance(layer, (str, os.PathLike)):
        return os.fspath(layer)
    if isinstance(layer, tuple) and len(layer) == 2 and isinstance(layer[1], dict):
        image, keys = layer
    else:
        image, keys = layer, {}
    if isinstance(image, (str, os.PathLike)):
        path = image
    elif store is None:
        raise ValueError("boldray: overlays: an image in memory needs a Study (give a path here)")
    else:
        path = store(image)
    parts = []
    for key, value in keys.items():
        key = key.replace("_", "-")
        if value is True:
            parts.append(key)
        elif value is None or value is False:
            continue
        elif key == "labels" and not isinstance(value, str):
            parts.append("labels=" + ",".join(value))
        else:
            parts.append(f"{key}={_text(value)}")
    return os.fspath(path) + (":" + ",".join(parts) if parts else "")


def _keywords(options, load, what="option", store=None):
    """Keyword options as the command line's words (cluster_size=10 -> --cluster-size 10): their
    kinds from the engine's option table, the words and the unknown-name error from the engine.
    ``overlays=[layer, ...]`` stands for ``--overlay`` given once per layer (_overlay_text)."""
    options = dict(options)
    layers = options.pop("overlays", None)
    if layers:
        options["overlay"] = [_overlay_text(layer, store) for layer in layers]
    keywords = []
    for name, value in options.items():
        if value is None or value is False:
            continue
        row = _OPTIONS.get(name.replace("_", "-"), {})
        if value is True:
            values = []  # a flag
        elif row.get("repeated"):  # one value a time it is given (clip planes, contrasts)
            one = isinstance(value, str) if row.get("type") == "text" else np.ndim(value) == 1
            values = [_text(v) for v in ([value] if one else value)]
        else:
            values = [_text(value, row.get("type", ""))]
        keywords.append((name, values))
    try:
        return _boldray.keyword_words(keywords, load, what)
    except _boldray.Error as e:
        raise ValueError(f"boldray: {e}") from None


def _with_scene(scene, words, load):
    """``words`` with the options of scene file ``scene`` (of the load or the picture group)
    first, but those ``words`` give themselves (``--scene``)."""
    if scene is None:
        return words
    try:
        return _boldray.with_scene(_path(scene), words, load)
    except _boldray.Error as e:
        raise ValueError(f"boldray: {e}") from None


def _array_source(array, affine, name):
    array = np.asarray(array)
    if array.dtype.kind == "b":
        raise ValueError(f"boldray: {name}: dtype bool is not supported (use uint8)")
    dtype = array.dtype.newbyteorder("=")
    if dtype not in _DATATYPES:
        raise ValueError(f"boldray: {name}: dtype {array.dtype} is not supported "
                         f"(supported: {', '.join(str(d) for d in _DATATYPES)})")
    affine = np.asarray(affine, dtype=np.float64)
    if affine.shape != (4, 4):
        raise ValueError(f"boldray: {name}: the affine has shape {affine.shape}, not (4, 4)")
    if not np.all(np.isfinite(affine)):
        raise ValueError(f"boldray: {name}: the affine holds a non-finite value")
    # NIfTI stores x fastest: a Fortran-ordered array is used where it is, without a copy.
    array = np.asfortranarray(array)
    big = array.dtype.byteorder == ">" or (array.dtype.byteorder == "=" and sys.byteorder == "big")
    header = _boldray.array_header(list(array.shape), _DATATYPES[dtype], big,
                                   affine.ravel().tolist())
    return (name, header, array.reshape(-1, order="F").view(np.uint8))


def _nibabel_source(image, name):
    """A nibabel image as its file would be: the header nibabel would write, the stored values."""
    import nibabel as nib
    image = image.__class__(image.dataobj, image.affine, image.header)
    image.update_header()  # what to_filename() does first: sform/qform from the affine
    header = image.header.copy()
    if nib.is_proxy(image.dataobj):
        data = np.asanyarray(image.dataobj.get_unscaled())  # stored values; the header scales
        # nib.load() moves a file's scaling into the proxy and leaves scl_slope nan in the
        # header: put it back, or the raw integers would be drawn (nibabel's functional.nii:
        # slope 0.0754, inter 3100.8).
        header.set_slope_inter(image.dataobj.slope, image.dataobj.inter)
    else:
        data = np.asanyarray(image.dataobj)  # the values themselves
        header.set_data_dtype(data.dtype)
        header.set_slope_inter(None, None)
    header.set_data_shape(data.shape)
    native = "<" if sys.byteorder == "little" else ">"
    if not data.dtype.isnative:
        data = data.astype(data.dtype.newbyteorder("="))
    if header.endianness != native:
        header = header.as_byteswapped(native)
    header["vox_offset"] = header.single_vox_offset
    data = np.asfortranarray(data)
    block = header.binaryblock + b"\0\0\0\0"  # no extensions
    return (name, block, data.reshape(-1, order="F").view(np.uint8))


def _source(value, role):
    if value is None:
        return None
    if isinstance(value, (str, os.PathLike)):
        return _path(value)
    if isinstance(value, tuple) and len(value) == 2:
        return _array_source(value[0], value[1], f"<{role} array>")
    if hasattr(value, "dataobj") and hasattr(value, "affine") and hasattr(value, "header"):
        return _nibabel_source(value, f"<{role} nibabel image>")
    raise ValueError(f"boldray: {role}: give a path, a nibabel image or an (array, affine) pair, "
                     f"not {type(value).__name__}")


class Image(np.ndarray):
    """A rendered picture: an (H, W, 4) uint8 array that shows itself in Jupyter."""

    def _repr_png_(self):
        from PIL import Image as PilImage
        buffer = _io.BytesIO()
        PilImage.fromarray(np.asarray(self)).save(buffer, format="PNG")
        return buffer.getvalue()


class Study:
    """An anatomy, an optional run (or statistical map) and its activity, ready to render.

    Load options are ``boldray render``'s: storage, align, baseline, blocks, events, hrf_lag,
    rolling, measure, smooth_time, smooth_width, cluster_size, cluster_connectivity,
    cluster_run, difference_volumes, max_memory, cache_mb.
    """

    def __init__(self, anat, func=None, scene=None, **load_options):
        if "events" in load_options and load_options["events"] is not None:
            load_options["events"] = _path(load_options["events"])
        words = _with_scene(scene, _keywords(load_options, True, "load option"), True)
        self._study = _boldray.Study(_source(anat, "anat"), _source(func, "func"), words)
        self._layer_folder = None  # the files of layers given in memory, while the study lives

    def _store_layer(self, image):
        """A layer given in memory (a nibabel image, an (array, affine) pair) as a NIfTI file the
        engine reads as it reads any layer's: named by its content, so that the same image is one
        file, loaded once (the engine keeps a layer's data by its path)."""
        import hashlib
        import tempfile
        name, header, data = _source(image, "overlay")
        digest = hashlib.sha1(header)
        digest.update(data)
        if self._layer_folder is None:
            self._layer_folder = tempfile.TemporaryDirectory(prefix="boldray-layers-")
        path = os.path.join(self._layer_folder.name, digest.hexdigest()[:20] + ".nii")
        if not os.path.exists(path):
            with open(path + ".part", "wb") as f:  # written whole, then renamed
                f.write(header)
                f.write(data)
            os.replace(path + ".part", path)
        return path

    def _words(self, options, load=False, what="option"):
        options = dict(options)
        scene = options.pop("scene", None)
        return _with_scene(scene, _keywords(options, load, what, self._store_layer), load)

    n_time_points = property(lambda self: self._study.n_time_points,
                             doc="time points of the run (0 without one)")
    tr = property(lambda self: self._study.tr, doc="repetition time, seconds")
    threshold = property(lambda self: self._study.threshold,
                         doc="the default activity threshold (3.5 x robust noise sigma)")
    warnings = property(lambda self: list(self._study.warnings))

    def render(self, mode=None, time=None, size=None, azimuth=None, elevation=None, zoom=None,
               window=None, threshold=None, renderer=None, **appearance):
        """The picture ``boldray render`` draws with these options, as an (H, W, 4) uint8 Image
        (alpha: the ray's opacity). Every appearance option of ``boldray render`` is a keyword;
        unset, ``render``'s defaults (512x512, azimuth 0, elevation 0, zoom 1, renderer auto) or
        those of the scene file ``scene=PATH`` (``save_scene``, ``--save-scene``)."""
        options = dict(mode=mode, time=time, size=size, azimuth=azimuth, elevation=elevation,
                       zoom=zoom, window=window, threshold=threshold, renderer=renderer)
        options.update(appearance)
        return self._study.render(self._words(options)).view(Image)

    def figure(self, path, layout="lateral-medial", title=None, colorbar=True,
               orientation_labels=True, scale_bar=True, dpi=None, caption=None, **view):
        """Writes a figure as ``boldray figure``: the views ``layout`` names (lateral-medial,
        left-right, four, "row:AZ,EL;AZ,EL;..."; None: the one view ``render`` draws, as
        ``boldray render --colorbar ...``) at one scale, a colour bar per layer with its units
        and thresholds, orientation labels, a scale bar (``scale_bar``: True for a round length,
        or the mm), ``title`` above and ``caption`` below, to PATH.png, PATH.svg or PATH.pdf
        (``dpi``: recorded in the PNG, the page's size in SVG/PDF). View options are
        ``render``'s. Returns ``path``."""
        request = _boldray.FigureRequest()
        request.layout = layout or ""
        request.title = title or ""
        request.caption = caption or ""
        request.colorbar = bool(colorbar)
        request.orientation_labels = bool(orientation_labels)
        request.scale_bar_mm = (-1.0 if scale_bar is True else float(scale_bar or 0))
        request.dpi = float(dpi or 0)
        try:
            self._study.figure(os.fspath(path), self._words(view), request, layout is not None)
        except _boldray.Error as e:
            raise ValueError(f"boldray: {e}") from None
        return path

    def save_scene(self, path, layout=None, title=None, **view):
        """Writes a scene file (``--save-scene``): this study's load options and the picture
        ``view`` asks for, without the data files, for ``render(scene=path)``,
        ``Study(..., scene=path)`` or ``boldray render --scene PATH`` on this data or other."""
        more = [(k, v) for k, v in (("layout", layout), ("title", title)) if v]
        self._study.save_scene(os.fspath(path), self._words(view), more)
        return path

    def movie(self, path, kind="time", frames=72, frames_per_volume=1, fps=None, **view):
        """Writes a movie as ``boldray render --movie``: ``kind`` "time" (the run) or
        "turntable"; PATH.mp4, PATH.gif or a folder of PNG frames."""
        if kind not in ("time", "turntable"):
            raise ValueError(f"boldray: kind: '{kind}' is not time or turntable")
        self._study.movie(os.fspath(path), kind == "turntable", frames, frames_per_volume,
                          fps or 0, self._words(view))
        return path

    def to_html(self, path, title="boldray", **view):
        """Writes one HTML file with the web viewer and this study inside, as ``boldray
        export``: it opens from disk in a browser (no server, no network) on this view, with
        the whole viewer working. View options are ``render``'s. Returns ``path``."""
        page = self._study.export_page(self._words(view), title)
        temporary = os.fspath(path) + ".part"
        with open(temporary, "wb") as f:
            f.write(page)
        os.replace(temporary, path)
        return path

    def show_interactive(self, height=720, title="boldray", **view):
        """The same viewer in a Jupyter output (an iframe holding the page), which stays in the
        notebook's HTML when it is exported (``jupyter nbconvert --to html``)."""
        return Interactive(self._study.export_page(self._words(view), title), height)

    def clusters(self, time=None, atlas=None, atlas_labels=None, **options):
        """The clusters of the picture ``render`` would draw (``boldray clusters --json``): a
        dict with the time point, thresholds and connectivity, and ``clusters``, largest first,
        each with its sign, size (voxels, mm3), peak value and position (mm), centre of mass
        and, with ``atlas`` ("aal", "aicha", "jhu" or a label image), the peak's label and the
        regions it overlaps. Threshold options are ``render``'s keywords."""
        words = self._words(dict(options, time=time))
        # An atlas is a name or a file (the engine says which, and which names there are).
        return json.loads(self._study.clusters(words, os.fspath(atlas) if atlas else "",
                                               _path(atlas_labels) if atlas_labels else ""))

    def activity(self, t):
        """The activity of time point ``t`` on the run's grid, (x, y, z) float32."""
        return self._study.activity(int(t))

    def time_course(self, world_mm):
        """The signal over the run at the run's voxel nearest to ``world_mm`` (x, y, z in RAS+
        mm): the activity, or for the paper's difference the signal minus its baseline."""
        values, baseline, is_activity, index, fitted = self._study.time_course(*map(float, world_mm))
        return values if is_activity else values - np.float32(baseline)

    def model_time_course(self, world_mm):
        """With ``glm=True``: at the run's voxel nearest to ``world_mm``, the run cleaned of the
        model's drift, confounds and constant, and the model's fit, both in % signal change
        (as FSL's FEAT report plots them). Empty arrays outside the model's mask."""
        values, _, _, _, fitted = self._study.time_course(*map(float, world_mm))
        return {"data": values, "fit": fitted}


class LiveStudy(Study):
    """A run while it is acquired (``boldray.follow``): iterate to take each volume in as it
    appears — realigned, the model updated — until the run ends; each step yields the volume's
    record. ``render``, ``figure``, ``clusters`` and the rest draw the run so far (the model's
    map by default)."""

    def __init__(self, folder, anat=None, timeout=30, realign_to=0, fd_limit=0.5,
                 motion_confounds=False, ar_every=10, censor=False, **load_options):
        if "events" in load_options and load_options["events"] is not None:
            load_options["events"] = _path(load_options["events"])
        if anat is not None:
            load_options["anat"] = _path(anat)
        words = _keywords(load_options, True, "load option")
        if realign_to is None or realign_to == "off":
            realign_to = -1
        self._study = _boldray.Study(words, _path(folder), float(timeout), int(realign_to),
                                     float(fd_limit), bool(motion_confounds), int(ar_every),
                                     bool(censor))
        self._layer_folder = None

    def next(self):
        """Waits for the next volume and takes it in; its record, or None once the run has
        ended (nothing new for ``timeout`` seconds)."""
        return self.volumes[-1] if self._study.next() else None

    def __iter__(self):
        while True:
            record = self.next()
            if record is None:
                return
            yield record

    @property
    def volumes(self):
        """Every volume taken in: dicts of path, translation (mm), rotation (radians), fd
        (framewise displacement, mm), flagged, censored (left out of the model), and the
        milliseconds read, realign and model took."""
        keys = ("path", "translation", "rotation", "fd", "flagged", "read_ms", "realign_ms",
                "model_ms", "censored")
        return [dict(zip(keys, v)) for v in self._study.live_volumes]

    @property
    def warnings(self):
        return list(self._study.live_warnings())

    def z(self):
        """The live model's z map (its first contrast) on the run's grid, as a nibabel image
        (``(array, affine)`` without nibabel); None before the model can be fitted."""
        z = self._study.live_z()
        if z is None:
            return None
        affine = np.array(self._study.run_affine, dtype=np.float64).reshape(4, 4)
        try:
            import nibabel
            return nibabel.Nifti1Image(z, affine)
        except ImportError:
            return z, affine


def follow(folder, events=None, anat=None, **options):
    """A live run (docs/live.md): the volumes appearing in ``folder`` (one NIfTI a volume, in
    name order), over ``anat`` (default: the folder's anat.nii.gz), with the model of
    ``events`` (or ``blocks``). Options: timeout (seconds without a volume that end the run),
    realign_to (a volume, or "off"), fd_limit (mm), censor, motion_confounds, ar_every, and the
    model's and load options as keywords. Iterate the result to take the volumes in."""
    return LiveStudy(folder, anat=anat, events=events, **options)


def glm(func, events=None, blocks=None, **model):
    """A run's first-level GLM, as ``boldray glm`` fits it: ``events`` (a BIDS events.tsv) or
    ``blocks`` (rest, task[, offset] seconds), and the model's keywords — hrf, drift, high_pass,
    drift_order, slice_time_ref, oversampling, noise_model, confounds, confound_columns,
    contrast (one or a list), z_threshold / p_threshold / fdr / bonferroni, cluster_size, tr.

    Returns a dict: for the first contrast its maps by name — "effect", "variance", "t", "z",
    "p", "psc" (% signal change) and "z_thresholded" (z where the threshold and extent keep it,
    else 0) — as nibabel images (when nibabel is there, else ``(array, affine)``); "contrasts":
    every contrast's maps by label; "design": the design matrix's columns by name; "warnings".
    """
    if isinstance(func, os.PathLike) or isinstance(func, str):
        path = _path(func)
    elif hasattr(func, "get_filename") and func.get_filename():
        path = func.get_filename()  # a nibabel image of a file: the file itself
    else:
        raise ValueError("boldray: glm: func must be a run's path (or a nibabel image of a file)")
    options = dict(model, glm=True, events=_path(events) if events is not None else None,
                   blocks=blocks)
    contrasts, affine, names, columns, warnings = _boldray.glm(
        path, _keywords(options, True, "model option"))
    affine = np.array(affine, dtype=np.float64).reshape(4, 4)
    try:
        import nibabel
        wrap = lambda a: nibabel.Nifti1Image(a, affine)  # noqa: E731
    except ImportError:
        wrap = lambda a: (a, affine)  # noqa: E731
    by_label = {label: {stat: wrap(a) for stat, a in maps.items()}
                for label, _, maps in contrasts}
    result = dict(by_label[contrasts[0][0]])
    result["contrasts"] = by_label
    result["design"] = {name: np.asarray(c) for name, c in zip(names, columns)}
    result["warnings"] = list(warnings)
    return result


# The page is windows-1252 (frontend/web_export.h) as browsers decode it: Python's cp1252 leaves
# five bytes undefined, which browsers map to the C1 controls of the same value.
_WINDOWS_1252 = {b: (bytes([b]).decode("cp1252") if b not in (0x81, 0x8D, 0x8F, 0x90, 0x9D)
                     else chr(b)) for b in range(0x80, 0xA0)}


class Interactive:
    """An exported page shown in Jupyter: ``_repr_html_`` is an iframe whose ``srcdoc`` is the
    page, its bytes decoded as a browser decodes the file."""

    def __init__(self, page, height=720):
        self.page = page
        self.height = int(height)

    def _repr_html_(self):
        import html
        text = self.page.decode("latin-1").translate(_WINDOWS_1252)
        return (f'<iframe srcdoc="{html.escape(text, quote=True)}" style="width: 100%; '
                f'height: {self.height}px; border: 0" title="boldray"></iframe>')


def show(study, ax=None, **options):
    """Renders ``study`` with ``options`` and draws it with matplotlib (on ``ax`` if given)."""
    import matplotlib.pyplot as plt
    image = study.render(**options)
    ax = ax or plt.gca()
    ax.imshow(np.asarray(image))
    ax.set_axis_off()
    return ax
