"""vtpipe: Python access to vtpipe recordings (.vtlog), pure Python (numpy, pandas and
python3-protobuf from Debian). See docs/python.md.

    import vtpipe
    log = vtpipe.Log("runs/seed_grasp_vision_touch.vtlog")
    df = log.to_frame("left_slip.contacts")
"""

from ._log import Damage, Log, LogError, Record, Stream

__all__ = ["Log", "LogError", "Damage", "Record", "Stream"]
__version__ = "0.1"
