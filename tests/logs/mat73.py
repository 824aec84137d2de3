"""Write a MATLAB v7.3 file as MATLAB does (h5py): the 512-byte text header (userblock), one
dataset per variable holding the array transposed (MATLAB is column-major), a ``MATLAB_class``
attribute on each; char as uint16 codes, empty arrays as their dimensions with MATLAB_empty."""

import h5py
import numpy as np

_CLASS = {"f8": "double", "f4": "single", "i1": "int8", "u1": "uint8", "i2": "int16",
          "u2": "uint16", "i4": "int32", "u4": "uint32", "i8": "int64", "u8": "uint64"}


def _header() -> bytes:
    text = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Sun Dec 20 00:00:00 2026 " \
           b"HDF5 schema 1.00 ."
    return text.ljust(116, b" ") + b"\0" * 8 + b"\x00\x02" + b"IM"


def _class_attr(ds, name: str) -> None:
    ds.attrs.create("MATLAB_class", np.bytes_(name))


def write_mat73(path, variables: dict) -> list[str]:
    """Write ``variables`` (name -> array as scipy.io.loadmat gives it: numeric 2-D arrays and
    strings); returns the names written (structs, cells and objects are skipped)."""
    written = []
    with h5py.File(path, "w", userblock_size=512) as f:
        for name, v in variables.items():
            if name.startswith("__") or not isinstance(v, np.ndarray):
                continue
            if v.dtype.kind == "U":                     # char: one string per row
                width = max((len(s) for s in v), default=0)
                codes = np.array([[ord(c) for c in s.ljust(width)] for s in v], np.uint16)
                ds = f.create_dataset(name, data=codes.T)
                _class_attr(ds, "char")
            elif v.dtype.kind in "fiu":
                if v.size == 0:
                    ds = f.create_dataset(name, data=np.array(v.shape[::-1], np.uint64))
                    ds.attrs.create("MATLAB_empty", np.uint8(1))
                else:
                    ds = f.create_dataset(name, data=np.ascontiguousarray(v.T))
                _class_attr(ds, _CLASS[v.dtype.str[1:]])
            else:
                continue
            written.append(name)
    with open(path, "r+b") as fh:
        fh.write(_header())
    return written
