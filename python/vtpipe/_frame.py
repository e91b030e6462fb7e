"""Flattening decoded messages into pandas DataFrames and numpy arrays, driven by the
messages' descriptors (so it works for any schema a recording carries).

Columns of `to_frame`: `stamp_ns` (the record's stamp), then every field of the message
by its path: singular sub-messages are flattened with dots (`header.seq`,
`header.stamp_ns`), repeated sub-messages get one set of columns per index up to the
longest in the stream (`contacts[0].force_n`, `contacts[1].force_n`; NaN or None where a
message has fewer), repeated scalars are one numpy array per cell (`values`), enums are
their names (as `vtpipe log dump --json` writes them), maps are dicts.
"""

import re

import numpy as np

from google.protobuf.descriptor import FieldDescriptor as _F

_DTYPES = {
    _F.TYPE_FLOAT: np.float32, _F.TYPE_DOUBLE: np.float64,
    _F.TYPE_INT32: np.int32, _F.TYPE_SINT32: np.int32, _F.TYPE_SFIXED32: np.int32,
    _F.TYPE_INT64: np.int64, _F.TYPE_SINT64: np.int64, _F.TYPE_SFIXED64: np.int64,
    _F.TYPE_UINT32: np.uint32, _F.TYPE_FIXED32: np.uint32,
    _F.TYPE_UINT64: np.uint64, _F.TYPE_FIXED64: np.uint64,
    _F.TYPE_BOOL: np.bool_, _F.TYPE_ENUM: np.int32,
}


def _enum_names(field):
    names = {v.number: v.name for v in field.enum_type.values}
    return lambda v: names.get(v, v)


def _is_map(field):
    return (field.type == _F.TYPE_MESSAGE and field.label == _F.LABEL_REPEATED
            and field.message_type.GetOptions().map_entry)


def _columns(desc, msgs, prefix, out):
    for f in desc.fields:
        name = prefix + f.name
        key = f.name
        if _is_map(f):
            out[name] = [dict(getattr(m, key)) if m is not None else None for m in msgs]
        elif f.label == _F.LABEL_REPEATED and f.type == _F.TYPE_MESSAGE:
            lists = [getattr(m, key) if m is not None else () for m in msgs]
            longest = max((len(x) for x in lists), default=0)
            for j in range(longest):
                sub = [x[j] if len(x) > j else None for x in lists]
                _columns(f.message_type, sub, f"{name}[{j}].", out)
        elif f.label == _F.LABEL_REPEATED:
            dtype = _DTYPES.get(f.type, object)
            if f.type == _F.TYPE_ENUM:
                conv = _enum_names(f)
                out[name] = [np.array([conv(v) for v in getattr(m, key)], dtype=object)
                             if m is not None else None for m in msgs]
            else:
                out[name] = [np.array(getattr(m, key), dtype=dtype) if m is not None else None
                             for m in msgs]
        elif f.type == _F.TYPE_MESSAGE:
            sub = [getattr(m, key) if m is not None else None for m in msgs]
            _columns(f.message_type, sub, name + ".", out)
        else:
            vals = [getattr(m, key) if m is not None else None for m in msgs]
            if f.type == _F.TYPE_ENUM:
                conv = _enum_names(f)
                vals = [conv(v) if v is not None else None for v in vals]
            out[name] = vals


def to_frame(desc, messages, stamps):
    import pandas as pd

    out = {"stamp_ns": np.asarray(stamps, dtype=np.int64)}
    _columns(desc, list(messages), "", out)
    columns = {}
    for name, vals in out.items():
        if isinstance(vals, np.ndarray):
            columns[name] = vals
        elif vals and any(isinstance(v, (np.ndarray, dict)) for v in vals):
            s = np.empty(len(vals), dtype=object)
            s[:] = vals
            columns[name] = s
        else:
            columns[name] = pd.Series(vals, dtype=None if vals else object)
    return pd.DataFrame(columns)


_STEP = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?")


def _resolve(desc, field):
    """[(field descriptor, index or None)] of a path like `contacts[0].force_n`."""
    steps = []
    d = desc
    for part in field.split("."):
        m = _STEP.fullmatch(part)
        if m is None or d is None or m.group(1) not in d.fields_by_name:
            raise KeyError(f"{desc.full_name} has no field '{field}'")
        f = d.fields_by_name[m.group(1)]
        steps.append((f, int(m.group(2)) if m.group(2) is not None else None))
        d = f.message_type
    return steps


def to_numpy(desc, messages, field):
    """Field `field` (a path as in to_frame's columns) of each message, stacked:

    - a scalar field: shape (N,);
    - a repeated scalar: shape (N, k) if every message has the same k; and when the
      message holding it has integer `rows` and `cols` with rows * cols == k in every
      message (a TactileFrame's `values`), shape (N, rows, cols);
    - a repeated message's scalar field without an index (`contacts.force_n`): shape
      (N, longest), NaN where a message has fewer.

    float fields come out as float32, double as float64, integers as their width."""
    steps = _resolve(desc, field)
    last, last_index = steps[-1]
    if last.type == _F.TYPE_MESSAGE and last_index is None:
        raise ValueError(f"'{field}' is a message; name one of its fields")
    dtype = _DTYPES.get(last.type, object)
    msgs = list(messages)

    def walk(m, upto):
        for f, i in steps[:upto]:
            m = getattr(m, f.name)
            if i is not None:
                if i >= len(m):
                    return None
                m = m[i]
        return m

    # A repeated message without an index on the way: spread it as a second axis.
    spread = [k for k, (f, i) in enumerate(steps[:-1])
              if f.label == _F.LABEL_REPEATED and i is None]
    if spread:
        if len(spread) > 1 or last.label == _F.LABEL_REPEATED:
            raise ValueError(f"'{field}': index all but one repeated message on the path")
        k = spread[0]
        rest = steps[k + 1:]
        rows = []
        for m in msgs:
            parent = walk(m, k + 1)
            vals = []
            for item in parent:
                v = item
                for f, i in rest:
                    v = getattr(v, f.name)
                    if i is not None:
                        v = v[i] if i < len(v) else None
                        if v is None:
                            break
                vals.append(v)
            rows.append(vals)
        longest = max((len(r) for r in rows), default=0)
        fill_dtype = np.float64 if np.issubdtype(np.dtype(dtype), np.integer) else dtype
        out = np.full((len(msgs), longest), np.nan if fill_dtype != object else None,
                      dtype=fill_dtype)
        for n, r in enumerate(rows):
            out[n, :len(r)] = [np.nan if v is None else v for v in r]
        return out

    if last.label == _F.LABEL_REPEATED and last_index is None:
        arrays = [np.array(walk(m, len(steps)), dtype=dtype) for m in msgs]
        if not arrays:
            return np.zeros((0, 0), dtype=dtype)
        lengths = {len(a) for a in arrays}
        if len(lengths) != 1:
            raise ValueError(f"'{field}' has {sorted(lengths)} values in different messages; "
                             "read them with to_frame")
        stacked = np.stack(arrays)
        holder = walk_holder = steps[-2][0].message_type if len(steps) > 1 else desc
        if "rows" in holder.fields_by_name and "cols" in holder.fields_by_name:
            parents = [walk(m, len(steps) - 1) for m in msgs]
            shapes = {(p.rows, p.cols) for p in parents}
            if len(shapes) == 1:
                r, c = shapes.pop()
                if r * c == stacked.shape[1]:
                    return stacked.reshape(len(msgs), r, c)
        del walk_holder
        return stacked

    vals = [walk(m, len(steps)) for m in msgs]
    if any(v is None for v in vals):
        fill = np.float64 if np.issubdtype(np.dtype(dtype), np.integer) else dtype
        return np.array([np.nan if v is None else v for v in vals], dtype=fill)
    return np.array(vals, dtype=dtype)
