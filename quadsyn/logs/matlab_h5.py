"""MATLAB v7.3 (.mat saved with ``-v7.3``: an HDF5 file behind a 512-byte header), read with h5py.

The variables come back as ``scipy.io.loadmat`` gives those of a v5 file, so the rest of the
MATLAB reader sees one layout: numeric matrices 2-D in MATLAB's orientation (HDF5 holds them
transposed, MATLAB being column-major), ``char`` as an array of strings (one per row), complex
values complex, ``logical`` as uint8, empty arrays empty. Cells come back as object arrays,
structs as structured arrays and sparse matrices as scipy sparse matrices: each is then refused
by :func:`quadsyn.logs.matlab.numeric` with the same message as from a v5 file. MATLAB's
internal groups (``#refs#``, ``#subsystem#``) are not variables.
"""

from __future__ import annotations

import numpy as np

HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
USERBLOCK = 512          # MATLAB writes the HDF5 data after a 512-byte text header
_INTS = {"int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64"}


def is_v73(path) -> bool:
    """True if ``path`` is a MATLAB v7.3 file: its header says so and HDF5 data follows it."""
    with open(path, "rb") as fh:
        head = fh.read(USERBLOCK + len(HDF5_SIGNATURE))
    return head[:10] == b"MATLAB 7.3" or head[USERBLOCK:] == HDF5_SIGNATURE


def _attr(obj, name: str) -> str:
    v = obj.attrs.get(name)
    if v is None:
        return ""
    return v.decode("ascii", "replace") if isinstance(v, bytes) else str(v)


def _dataset(ds):
    cls = _attr(ds, "MATLAB_class")
    if int(np.asarray(ds.attrs.get("MATLAB_empty", 0)).ravel()[0]):
        dims = np.asarray(ds[()]).ravel()         # an empty array stores its dimensions
        shape = tuple(int(d) for d in dims[::-1]) if dims.size else (0, 0)
        if cls == "char":
            return np.array([""])
        kind = cls if cls in _INTS else "uint8" if cls == "logical" else \
            "float32" if cls == "single" else "float64"
        return np.zeros(shape, dtype=kind)
    data = ds[()]
    if cls == "cell":
        out = np.empty(np.shape(data)[::-1], dtype=object)
        for idx in np.ndindex(out.shape):
            out[idx] = _value(ds.file[data[idx[::-1]]])
        return out
    arr = np.asarray(data)
    if arr.dtype.names and set(arr.dtype.names) == {"real", "imag"}:
        arr = arr["real"] + 1j * arr["imag"]
    arr = arr.T
    if cls == "char":
        rows = np.atleast_2d(arr)
        return np.array(["".join(map(chr, r)) for r in rows])
    if cls == "logical":
        return arr.astype(np.uint8)
    if cls in _INTS:
        return arr.astype(cls)
    return arr


def _value(obj):
    import h5py
    if isinstance(obj, h5py.Dataset):
        return _dataset(obj)
    cls = _attr(obj, "MATLAB_class")
    if "MATLAB_sparse" in obj.attrs:
        from scipy.sparse import csc_matrix
        m = int(np.asarray(obj.attrs["MATLAB_sparse"]).ravel()[0])
        jc = np.asarray(obj["jc"][()], int)
        data = np.asarray(obj["data"][()]) if "data" in obj else np.zeros(0)
        ir = np.asarray(obj["ir"][()], int) if "ir" in obj else np.zeros(0, int)
        return csc_matrix((data, ir, jc), shape=(m, jc.shape[0] - 1))
    # a struct (or an object saved as one): its fields, as a 1x1 structured array
    names = [k for k in obj.keys()] if cls in ("struct", "") else []
    out = np.zeros((1, 1), dtype=[(n, object) for n in names] or [("value", object)])
    for n in names:
        out[n][0, 0] = _value(obj[n])
    return out


def load_mat73(path) -> dict:
    """The variables of a v7.3 file as :func:`scipy.io.loadmat` returns those of a v5 file (with
    ``__header__``: the file's 116-byte text header)."""
    import h5py
    with open(path, "rb") as fh:
        header = fh.read(116).rstrip(b" \0")
    out: dict = {"__header__": header, "__version__": "7.3", "__globals__": []}
    with h5py.File(path, "r") as f:
        for name in f:
            if name.startswith("#"):
                continue
            out[name] = _value(f[name])
    return out
